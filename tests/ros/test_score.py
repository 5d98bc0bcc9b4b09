"""/rig/score live: the scripted detector (tests/ros/scripted_detector.py)
against the running node, the Score message's values worked out by hand
from the definitions (README, "Scoring a detector").

The rig runs healthy at 700 rad/s, an inner-ring defect appears at
t = 3.2 s (a scenario event); the node runs at 1.5x real time, so its
stamps are simulated time. The detector reports at every state stamp that
is a multiple of 0.5 s, fault = true at the outer ring from 3.0 s on:

- faulty, onset 3.2 s (the truth's);
- false alarm: the report at 3.0 s says fault before the onset;
- detected: the first fault = true report at or after the onset is at
  3.5 s, delay 3.5 - 3.2 = 0.3 s;
- location wrong: it names the outer ring, the defect is on the inner;
- fault_reports: the reports received so far minus those stamped before
  3.0 s (fault = false)."""

import subprocess
import sys

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy

from rotor_rig_msgs.msg import FaultReport, Score

from conftest import REPO
from rig_helpers import Collector, stamp_ns

SCENARIO = """description: inner-ring defect onset at 3.2 s
rig: defect
set:
  defect.present: false
duration: 5.0
speed:
  - { hold: 700.0, for: 5.0 }
events:
  - at: 3.2
    defect: { present: true, depth: 20.0e-6, length: 10.0e-3, initial_angle: 0.0 }
"""

RELIABLE100 = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
SCRIPTED = [sys.executable, str(REPO / "tests" / "ros" / "scripted_detector.py")]


def test_the_live_score_equals_the_hand_computed_one(tmp_path, ros):
    scenario = tmp_path / "onset.yaml"
    scenario.write_text(SCENARIO)
    scores = Collector(ros, Score, "/rig/score", RELIABLE100)
    reports = Collector(ros, FaultReport, "/rig/fault_reports", RELIABLE100)
    detector = subprocess.Popen(SCRIPTED + ["--fault-from", "3.0", "--location", "outer"], env=ros.env(),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert ros.spin_until(lambda: ros.node.count_publishers("/rig/fault_reports") > 0, timeout=30), \
            "the scripted detector did not start"
        rig = ros.start_rig("-p", f"scenario:={scenario}", "-p", "real_time_factor:=1.5",
                            node_args=("--sim-duration-s", "5.0"))
        ros.spin_until(lambda: not rig.alive(), timeout=60)
        assert rig.finish(timeout=10) == 0, "\n".join(rig.output()[-20:])
        ros.spin_for(1.0)
    finally:
        detector.terminate()
        detector.wait(timeout=20)
    assert scores.msgs, "no Score on /rig/score"
    last = scores.msgs[-1]
    got = [stamp_ns(r.header.stamp) for r in reports.msgs]
    # The detector heard the rig before the report that matters (3.0 s).
    assert 3_000_000_000 in got, got
    assert last.detector == "scripted"
    assert (last.faulty, last.detected, last.location_correct, last.false_alarm) == (True, True, False, True)
    assert last.onset_s == pytest.approx(3.2, abs=1e-9)
    assert last.delay_s == pytest.approx(0.3, abs=1e-9)
    early = sum(1 for t in got if t < 3_000_000_000)
    assert 0 < last.reports <= len(got)
    assert last.reports >= sum(1 for t in got if t <= 4_000_000_000)
    assert last.fault_reports == last.reports - early
    # Before the onset the score says healthy so far: not faulty, nothing detected.
    before = [s for s in scores.msgs if stamp_ns(s.header.stamp) < 3_200_000_000]
    assert before and all(not s.faulty and not s.detected for s in before)
