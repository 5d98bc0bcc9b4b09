"""launch-scripts/record.py writes an MCAP bag that rosbags reads back."""

import subprocess
import sys

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore, get_types_from_msg

from conftest import REPO


def test_record_to_mcap(ros, tmp_path):
    ros.start_rig("-p", "real_time_factor:=3.0")
    bag = tmp_path / "bag"
    rec = subprocess.run([sys.executable, str(REPO / "launch-scripts" / "record.py"), "--out", str(bag),
                          "--duration", "4"], env=ros.env(), capture_output=True, text=True, timeout=120)
    assert rec.returncode == 0, rec.stdout + rec.stderr
    # one naming scheme with rotor-rig record and ros2 bag record
    assert [p.name for p in bag.glob("*.mcap")] == ["bag_0.mcap"], list(bag.iterdir())
    store = get_typestore(Stores.ROS2_JAZZY)
    for f in sorted((REPO / "msg" / "msg").glob("*.msg")):
        store.register(get_types_from_msg(f.read_text(), f"rotor_rig_msgs/msg/{f.stem}"))
    counts = {}
    stamps = []
    with Reader(bag) as reader:
        for conn, t, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == "/rig/displacement":
                msg = store.deserialize_cdr(raw, conn.msgtype)
                assert msg.samples_per_channel == 512 and msg.sample_rate_hz == 25600.0
                assert np.all(np.isfinite(msg.data))
                stamps.append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
    assert counts.get("/rig/displacement", 0) >= 20, (counts, rec.stdout)
    assert counts.get("/rig/acceleration", 0) >= 20, counts
    assert counts.get("/rig/state", 0) >= 20, counts
    assert counts.get("/clock", 0) >= 5, counts
    assert counts.get("/diagnostics", 0) >= 1, counts
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
