"""`rotor-rig record`: a scenario written into a rosbag2 (MCAP) bag without
DDS, read back with rosbags (AnyReader) and with mcap-ros2-support; and the
same scenario run live by the node and recorded by launch-scripts/record.py,
compared message for message with the offline bag.

The scenario is 1 s of simulated time (tests/ros/data/short_scenario.yaml):
1 s = 51 200 steps = 25 600 samples = 50 blocks of 512 per sensor stream;
states at 20 Hz of simulated time, both ends included: 21; /clock at the
end of each 10 ms tick: 100.
"""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO
from rig_helpers import rig_interface

SCENARIO = Path(__file__).resolve().parent / "data" / "short_scenario.yaml"
TOOL = REPO / "target" / "release" / "rotor-rig"
DURATION_S = 1.0
SAMPLE_RATE, BLOCK, STATE_HZ, TICK_S = 25_600, 512, 20.0, 0.01
N_BLOCKS = int(DURATION_S * SAMPLE_RATE) // BLOCK
N_STATES = int(round(DURATION_S * STATE_HZ)) + 1
N_CLOCKS = int(round(DURATION_S / TICK_S))
# What every bag holds: the table's session topics (`rotor-rig interface`).
SESSION = rig_interface.topics(writers=("session",))
TYPES = {t["full_name"]: t["type"] for t in SESSION}
SENSOR_TOPICS = [t["full_name"] for t in SESSION if t["sensor_set"] is not None]
# Per topic: a block per 20 ms of each sensor set, a state and a truth per
# state instant, a /clock per tick.
COUNTS = {**{t: N_BLOCKS for t in SENSOR_TOPICS}, "/rig/state": N_STATES, "/rig/truth": N_STATES,
          "/clock": N_CLOCKS}
# RigState fields only the live node knows (0 in an offline recording).
NODE_ONLY = {"real_time_factor", "overruns", "refused_commands"}


def _typestore():
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg
    store = get_typestore(Stores.ROS2_JAZZY)
    for f in sorted((REPO / "msg" / "msg").glob("*.msg")):
        store.register(get_types_from_msg(f.read_text(), f"rotor_rig_msgs/msg/{f.stem}"))
    return store


def _record(out: Path, *extra: str) -> None:
    if not TOOL.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "rotor-rig"], cwd=REPO, check=True)
    r = subprocess.run([str(TOOL), "record", "--scenario", str(SCENARIO), "--out", str(out), *extra],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr


def _same(x, y) -> bool:
    """Field by field: arrays (per-support fields, the truth's defects) item
    by item, nested messages (rosbags dataclasses, compared by identity
    otherwise) by their fields."""
    if hasattr(y, "__dataclass_fields__"):
        return all(_same(getattr(x, f), getattr(y, f)) for f in y.__dataclass_fields__)
    if isinstance(y, (list, np.ndarray)):
        return len(x) == len(y) and all(_same(a, b) for a, b in zip(x, y))
    return x == y


def _stamp(h) -> int:
    return h.stamp.sec * 10**9 + h.stamp.nanosec


def _read(bag: Path, store) -> dict[str, list]:
    from rosbags.highlevel import AnyReader
    out: dict[str, list] = {}
    with AnyReader([bag], default_typestore=store) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    for v in out.values():
        v.sort(key=lambda p: p[0])
    return out


@pytest.fixture(scope="module")
def offline_bag(tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp("offline") / "short"
    _record(bag)
    return bag


def test_offline_bag_reads_back_with_rosbags(offline_bag):
    from rosbags.highlevel import AnyReader
    store = _typestore()
    with AnyReader([offline_bag], default_typestore=store) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert {t: c.msgtype for t, c in conns.items()} == TYPES
        assert {t: c.msgcount for t, c in conns.items()} == COUNTS
        # rosbags counts the end inclusively (end_time = last stamp + 1 ns).
        assert reader.duration == int(DURATION_S * 1e9) + 1
        assert reader.start_time == 0
        qos = {t: c.ext.offered_qos_profiles[0] for t, c in conns.items()}
        assert qos["/rig/displacement"].reliability.name == "BEST_EFFORT"
        assert qos["/rig/state"].reliability.name == "RELIABLE"
        assert qos["/clock"].depth == 1
    msgs = _read(offline_bag, store)
    for topic in SENSOR_TOPICS:
        stamps = [_stamp(m.header) for _, m in msgs[topic]]
        # Contiguous: block b starts at exactly b x 20 ms; log time = stamp.
        assert stamps == [b * 20_000_000 for b in range(N_BLOCKS)]
        assert [t for t, _ in msgs[topic]] == stamps
        for _, m in msgs[topic]:
            assert m.samples_per_channel == BLOCK and m.sample_rate_hz == SAMPLE_RATE
            assert len(m.data) == BLOCK * len(m.channel_names)
            assert np.all(np.isfinite(m.data))
    states = [m for _, m in msgs["/rig/state"]]
    assert [_stamp(s.header) for s in states] == [j * 50_000_000 for j in range(N_STATES)]
    # Ground truth, stamped as the states: the scenario removes the defect at 0.5 s.
    truths = [m for _, m in msgs["/rig/truth"]]
    assert [_stamp(t.header) for t in truths] == [_stamp(s.header) for s in states]
    assert [len(t.defects) for t in truths] == [int(j * 0.05 <= 0.5 + 1e-9) for j in range(N_STATES)]
    assert all(t.defects[0].depth_m > 0 and t.defects[0].line_hz == t.inner_defect_freq_hz > 0
               for t in truths if len(t.defects))
    clocks = [_stamp(type("H", (), {"stamp": m.clock})) for _, m in msgs["/clock"]]
    assert clocks == [(k + 1) * 10_000_000 for k in range(N_CLOCKS)]


def test_offline_bag_reads_back_with_mcap_ros2(offline_bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    counts: dict[str, int] = {}
    last: dict[str, int] = {}
    (mcap_file,) = offline_bag.glob("*.mcap")
    assert mcap_file.name == "short_0.mcap"
    with open(mcap_file, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()} == TYPES
        assert all(c.message_encoding == "cdr" and "offered_qos_profiles" in c.metadata
                   for c in summary.channels.values())
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic in SENSOR_TOPICS:
                s = decoded.header.stamp.sec * 10**9 + decoded.header.stamp.nanosec
                assert s == message.log_time
                if channel.topic in last:
                    assert s - last[channel.topic] == 20_000_000
                last[channel.topic] = s
    assert counts == COUNTS


def _wait_exit(proc: subprocess.Popen, timeout: float) -> str:
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGTERM)
        out, _ = proc.communicate(timeout=20)
    return out or ""


def test_live_recording_matches_the_offline_bag(ros, tmp_path, offline_bag):
    # The recorder first; the node waits until it is subscribed to every
    # data topic (each sensor set's, state, truth, /clock), then runs the scenario
    # at 2x (sim time base, /clock on) and stops at its end.
    live = tmp_path / "live"
    topics = [arg for t in TYPES for arg in ("--topic", t)]
    rec = subprocess.Popen([sys.executable, str(REPO / "launch-scripts" / "record.py"), "--out", str(live),
                            "--use-sim-time", *topics, "--duration", "120"],
                           env=ros.env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        rig = ros.start_rig("-p", f"scenario:={SCENARIO}", "-p", "real_time_factor:=2.0",
                            node_args=("--sim-duration-s", str(DURATION_S), "--wait-for-subscribers", "60"))
        assert rig.finish(timeout=120) == 0, "\n".join(rig.output())
        # It waited for the recorder on every data topic, truth included.
        assert any("every data topic has a subscriber" in line for line in rig.output()), \
            "\n".join(rig.output())
        time.sleep(2.0)  # let the last reliable messages arrive
    finally:
        rec.send_signal(signal.SIGINT)
        rec_out = _wait_exit(rec, 30)
    assert rec.returncode == 0, rec_out
    store = _typestore()
    a, b = _read(live, store), _read(offline_bag, store)
    for topic in [t for t in TYPES if t != "/clock"]:
        got, want = [m for _, m in a.get(topic, [])], [m for _, m in b[topic]]
        assert len(got) == len(want) == COUNTS[topic], (topic, len(got), len(want), rec_out)
        for x, y in zip(got, want):
            assert _stamp(x.header) == _stamp(y.header), topic
            if topic not in SENSOR_TOPICS:
                for f in y.__dataclass_fields__:
                    if f in NODE_ONLY or f == "header":
                        continue
                    assert _same(getattr(x, f), getattr(y, f)), (topic, f, _stamp(y.header))
            else:
                assert list(x.channel_names) == list(y.channel_names)
                # Same seed, same ticks, same code (rotor_rig::session): bit for bit.
                assert np.array_equal(x.data, y.data), (topic, _stamp(x.header))
    # /clock: the node publishes it at each of its ticks (20 ms of simulated
    # time at 2x), the offline recorder at each 10 ms tick; both are
    # multiples of the tick and never go back.
    clocks = [m.clock.sec * 10**9 + m.clock.nanosec for _, m in a.get("/clock", [])]
    assert clocks and all(c % 10_000_000 == 0 for c in clocks)
    assert clocks == sorted(clocks) and clocks[-1] == int(DURATION_S * 1e9)


def test_a_scenario_the_rig_cannot_run_is_refused_before_running(ros, tmp_path):
    f = tmp_path / "too_fast.yaml"
    f.write_text("duration: 1.0\nspeed:\n  - { hold: 700.0, for: 0.5 }\n  - { hold: 1.0e6, for: 0.5 }\n")
    rig = ros.start_rig("-p", f"scenario:={f}", wait_ready=False)
    assert rig.finish() == 2
    out = "\n".join(rig.output())
    # file:line: reason, before anything runs.
    assert f"{f}:4:" in out and "drive.max_lp_speed" in out and "READY" not in out, out
