"""`rotor-rig record` and `campaign` interrupted as a careless user does it:
Ctrl-C (SIGINT) or SIGTERM leaves a closed bag that mcap's indexed reader
(its summary) and rosbags open, holding what its metadata.yaml says; kill -9
leaves an MCAP that mcap's stream reader recovers, and the next run says so
and completes. Every run bounded in memory (prlimit --as) and time."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from conftest import REPO

TOOL = REPO / "target" / "release" / "rotor-rig"
LIMIT = ["prlimit", "--as=4294967296", "--"]  # 4 GiB; a run needs about 100 MB


def _start(*args: str) -> subprocess.Popen:
    if not TOOL.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "rotor-rig"], cwd=REPO, check=True)
    return subprocess.Popen([*LIMIT, str(TOOL), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_partial(parent: Path, name: str, size: int, proc: subprocess.Popen) -> Path:
    """The partial folder of bag `name` once its MCAP holds more than `size` bytes."""
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        for p in parent.glob(f".{name}.partial-*") if parent.exists() else []:
            mcap = p / f"{name}_0.mcap"
            if mcap.exists() and mcap.stat().st_size > size:
                return p
        time.sleep(0.005)
    pytest.fail(f"no partial folder of {name}")


def _typestore():
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg
    store = get_typestore(Stores.ROS2_JAZZY)
    for f in sorted((REPO / "msg" / "msg").glob("*.msg")):
        store.register(get_types_from_msg(f.read_text(), f"rotor_rig_msgs/msg/{f.stem}"))
    return store


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_record_opens_in_mcap_and_rosbags(tmp_path, sig):
    from mcap.reader import make_reader
    from rosbags.highlevel import AnyReader
    bag = tmp_path / "bag"
    proc = _start("record", "--scenario", "runup", "--out", str(bag))
    _wait_partial(tmp_path, "bag", 4 << 20, proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode != 0 and "interrupted by a signal" in err, err
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    stopped_at = float(meta["custom_data"]["rotor_rig.interrupted_at_s"])
    with open(bag / "bag_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == meta["message_count"] > 0
    counts = {}
    last_clock = 0
    with AnyReader([bag], default_typestore=_typestore()) as reader:
        for conn, t, raw in reader.messages():
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == "/clock":
                last_clock = max(last_clock, t)
    assert sum(counts.values()) == meta["message_count"]
    for t in meta["topics_with_message_count"]:
        assert counts.get(t["topic_metadata"]["name"], 0) == t["message_count"]
    # The clock ran up to where the signal stopped the run (one 10 ms tick).
    assert abs(last_clock * 1e-9 - stopped_at) < 0.011


def test_campaign_killed_reruns_and_says_the_partial_bag_was_recoverable(tmp_path):
    from mcap.reader import make_reader
    from mcap.exceptions import McapError
    from mcap.records import Message
    from mcap.stream_reader import StreamReader
    campaign = tmp_path / "c.yaml"
    campaign.write_text("preset: defect\nduration: 8.0\nmatrix:\n  speed: [600.0, 700.0]\n")
    out = tmp_path / "ds"
    proc = _start("campaign", str(campaign), "--out", str(out))
    partial = _wait_partial(out, "job_0000", 2 << 20, proc)
    proc.kill()
    proc.communicate(timeout=60)
    mcap = partial / "job_0000_0.mcap"
    with open(mcap, "rb") as f:
        recovered = 0
        try:  # no summary: read as a stream, up to the record cut short
            for record in StreamReader(f).records:
                recovered += isinstance(record, Message)
        except (McapError, EOFError, ValueError):
            pass
    assert recovered > 0
    rerun = _start("campaign", str(campaign), "--out", str(out))
    stdout, err = rerun.communicate(timeout=300)
    assert rerun.returncode == 0, err
    assert "interrupted run" in err and "no summary" in err, err
    assert "2 job(s) written" in stdout, stdout
    for job in ("job_0000", "job_0001"):
        with open(out / job / f"{job}_0.mcap", "rb") as f:
            assert make_reader(f).get_summary() is not None
