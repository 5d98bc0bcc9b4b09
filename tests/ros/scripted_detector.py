#!/usr/bin/env python3
"""A detector whose reports are fixed in advance, for the known-answer tests
of ``rotor-rig evaluate`` (tests/ros/test_evaluate.py).

Listens to ``/rig/state`` and, at each state stamp that is a multiple of
``--period`` s, publishes a ``FaultReport`` stamped there: ``fault = true``
at ``--location`` from ``--fault-from`` s on (never without it). With
``--cheat`` it also subscribes to ``/rig/truth`` (evaluate must refuse it).
"""

from __future__ import annotations

import argparse
import math
import sys

import rclpy
import rclpy.executors
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rotor_rig_msgs.msg import FaultReport, RigState, RigTruth

CODES = {"inner": 0, "outer": 1, "roller": 2, "unknown": 255}


def main() -> int:
    args = rclpy.utilities.remove_ros_args(sys.argv)[1:]
    p = argparse.ArgumentParser()
    p.add_argument("--fault-from", type=float, default=None)
    p.add_argument("--location", choices=sorted(CODES), default="inner")
    p.add_argument("--period", type=float, default=0.5)
    p.add_argument("--cheat", action="store_true")
    opts = p.parse_args(args)
    rclpy.init(args=sys.argv)
    node = rclpy.create_node("scripted_detector")
    pub = node.create_publisher(FaultReport, "/rig/fault_reports",
                                QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    period_ns = round(opts.period * 1e9)

    def on_state(msg: RigState) -> None:
        t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if t % period_ns != 0:
            return
        r = FaultReport()
        r.header.stamp = msg.header.stamp
        r.detector = "scripted"
        r.fault = opts.fault_from is not None and t >= round(opts.fault_from * 1e9)
        r.location = CODES[opts.location] if r.fault else 255
        r.frequency_hz = math.nan
        r.confidence = 1.0 if r.fault else 0.0
        pub.publish(r)

    node.create_subscription(RigState, "/rig/state", on_state, 100)
    if opts.cheat:
        node.create_subscription(RigTruth, "/rig/truth", lambda _m: None, 10)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
