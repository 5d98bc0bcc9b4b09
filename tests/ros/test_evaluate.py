"""rotor-rig evaluate and play with known answers (issue 14, item 7).

Scripted detectors (tests/ros/scripted_detector.py) whose reports are fixed
in advance, on a two-job campaign (700 rad/s, defect present from t = 0 /
healthy), held 3 s: state messages at 0, 0.05, ... 3.0 s, reports at 0, 0.5,
..., 3.0 s (7 per job). Every expected score below is worked out by hand from
the definitions (README, "Scoring a detector")."""

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from rotor_rig_msgs.msg import RigState, RigTruth, SampleBlock

from conftest import REPO
from rig_helpers import rig_interface

CLI = Path(os.environ.get("ROTOR_RIG_CLI", REPO / "target" / "release" / "rotor-rig"))
SCRIPTED = [sys.executable, str(REPO / "tests" / "ros" / "scripted_detector.py")]
REFERENCE = [sys.executable, str(REPO / "examples" / "reference_detector.py")]
TYPES = {"rotor_rig_msgs/msg/SampleBlock": SampleBlock, "rotor_rig_msgs/msg/RigState": RigState,
         "rotor_rig_msgs/msg/RigTruth": RigTruth, "rosgraph_msgs/msg/Clock": Clock}


def get_message(name: str):
    return TYPES[name]

CAMPAIGN = """preset: defect
duration: 3.0
matrix:
  speed: [700.0]
  defect.present: [true, false]
"""


def evaluate(tmp_path, detector: list[str], domain: int, campaign: str = CAMPAIGN, extra=()):
    f = tmp_path / "c.yaml"
    f.write_text(campaign)
    out = tmp_path / "out"
    cmd = [str(CLI), "evaluate", str(f), "--out", str(out), "--domain", str(domain),
           "--detector", " ".join(detector), *extra]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    return r, out


def rows(out: Path) -> list[dict]:
    with open(out / "scores.csv") as f:
        return list(csv.DictReader(f))


def test_fault_from_half_a_second_at_the_inner_ring(tmp_path, ros):
    # Job 0: defect from 0 (no healthy stretch); the first fault report is
    # 0.5 s: detected, delay 0.5 s, inner is right, no false alarm.
    # Job 1: healthy; reports 0.5 ... 3.0 s say fault: a false alarm.
    r, out = evaluate(tmp_path, SCRIPTED + ["--fault-from", "0.5", "--location", "inner"], ros.domain)
    assert r.returncode == 0, r.stdout + r.stderr
    got = rows(out)
    assert [(g["faulty"], g["detected"], g["delay_s"], g["location_correct"], g["false_alarm"])
            for g in got] == [("true", "true", "0.5", "true", "false"),
                              ("false", "false", "", "false", "true")], got
    s = json.loads((out / "summary.json").read_text())
    assert s["detection_rate"] == 1.0 and s["location_accuracy"] == 1.0
    # jobs with a healthy stretch: job 1 only; it has a false alarm.
    assert s["healthy_stretch_jobs"] == 1 and s["false_alarm_rate"] == 1.0
    assert s["median_delay_s"] == 0.5
    # The offline scorer agrees on the recorded reports.
    again = subprocess.run([str(CLI), "score", "--truth", str(out), "--reports", str(out / "reports"),
                            "--out", str(tmp_path / "again")], capture_output=True, text=True, timeout=60)
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "again" / "scores.csv").read_text() == (out / "scores.csv").read_text()


def test_never_a_fault_and_the_wrong_place(tmp_path, ros):
    r, out = evaluate(tmp_path, SCRIPTED, ros.domain)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert (s["detection_rate"], s["false_alarm_rate"], s["location_accuracy"]) == (0.0, 0.0, None)
    # Outer from 1.0 s: detected with delay 1.0 s, location wrong (inner is true).
    r, out = evaluate(tmp_path, SCRIPTED + ["--fault-from", "1.0", "--location", "outer"], ros.domain,
                      extra=("--index", "0"))
    assert r.returncode == 0, r.stdout + r.stderr
    job0 = rows(out)[0]
    assert (job0["detected"], job0["delay_s"], job0["location_correct"]) == ("true", "1.0", "false")


def test_a_detector_reading_the_truth_is_refused(tmp_path, ros):
    r, _ = evaluate(tmp_path, SCRIPTED + ["--cheat"], ros.domain, extra=("--index", "1"))
    assert r.returncode != 0
    assert "subscribes to /rig/truth" in r.stderr, r.stderr


def test_a_played_bag_is_received_as_recorded(tmp_path, ros):
    """play: every message of every topic arrives, with its stamps and in its order."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text("description: replay\nduration: 1.0\n")
    bag = tmp_path / "bag"
    rec = subprocess.run([str(CLI), "record", "--scenario", str(scenario), "--out", str(bag), "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert rec.returncode == 0, rec.stderr
    recorded: dict[str, list[bytes]] = {}
    types = {}
    with Reader(bag) as reader:
        for conn, _t, raw in reader.messages():
            recorded.setdefault(conn.topic, []).append(bytes(raw))
            types[conn.topic] = conn.msgtype
    got: dict[str, list[bytes]] = {t: [] for t in recorded}
    # The sensor sets' topics are best effort (the table's QoS).
    best_effort = {t["full_name"] for t in rig_interface.sensor_topics()}
    for topic, ty in types.items():
        reliable = topic not in best_effort
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE if reliable
                         else ReliabilityPolicy.BEST_EFFORT)
        ros.node.create_subscription(get_message(ty), topic, lambda m, t=topic: got[t].append(m), qos, raw=True)
    player = subprocess.Popen([str(CLI), "play", str(bag), "--rate", "1", "--wait-for-subscribers", "20"],
                              env=ros.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ros.spin_until(lambda: player.poll() is not None, timeout=120)
    ros.spin_for(1.0)
    assert player.returncode == 0, player.stderr.read()
    for topic, msgs in recorded.items():
        ty = get_message(types[topic])
        want = [deserialize_message(m, ty) for m in msgs]
        have = [deserialize_message(m, ty) for m in got[topic]]
        assert len(have) == len(want), (topic, len(have), len(want))
        assert have == want, topic


def test_reference_detector_at_paper_realism(tmp_path, ros):
    """Issue 14: 100 % detection, right locations, no false alarm at paper,
    on the shipped campaign (2 speeds x inner, outer, roller, none)."""
    campaign = (REPO / "config" / "diagnosis_campaign.yaml").read_text()
    r, out = evaluate(tmp_path, REFERENCE, ros.domain, campaign=campaign)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert (s["faulty_jobs"], s["healthy_stretch_jobs"]) == (6, 2), s
    assert s["detection_rate"] == 1.0, r.stdout
    assert s["location_accuracy"] == 1.0, r.stdout
    assert s["false_alarm_rate"] == 0.0, r.stdout


FAULT_CASES = """preset: defect
duration: 3.0
matrix:
  speed: [700.0]
  fault: [inner, outer, roller, none]
"""


def test_one_job_rerun_by_index_gives_its_row_again(tmp_path, ros):
    """--rate 0 (reliable topics never dropped) on the four fault cases, then
    job 3 alone with its score and reports deleted: scores.csv is the same
    bytes. Hand-computed rows: reports at 0, 0.5, ..., 3.0 s, fault = true
    at the outer ring from 1.0 s; onset 0 in the three faulty jobs."""
    detector = SCRIPTED + ["--fault-from", "1.0", "--location", "outer"]
    r, out = evaluate(tmp_path, detector, ros.domain, campaign=FAULT_CASES, extra=("--rate", "0"))
    assert r.returncode == 0, r.stdout + r.stderr
    want = ("job,speed,fault,faulty,detected,delay_s,location_correct,false_alarm\n"
            "0,700.0,inner,true,true,1.0,false,false\n"
            "1,700.0,outer,true,true,1.0,true,false\n"
            "2,700.0,roller,true,true,1.0,false,false\n"
            "3,700.0,none,false,false,,false,true\n")
    first = (out / "scores.csv").read_text()
    assert first == want, first
    shutil.rmtree(out / "reports" / "job_0003")
    (out / "scores" / "job_0003.json").unlink()
    r, out = evaluate(tmp_path, detector, ros.domain, campaign=FAULT_CASES, extra=("--rate", "0", "--index", "3"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert (out / "reports" / "job_0003").is_dir()
    assert (out / "scores.csv").read_text() == first
