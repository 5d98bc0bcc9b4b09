#!/usr/bin/env python3
"""Real-time factor of the node running free (real_time_factor 0) with every
sensor publishing to a subscriber, against the bare library's in the same
run. Started by tests/ros/bench.sh inside a private network namespace.

For each preset it runs, pinned to one core (taskset, when there are two or
more cores):
  1. `rotor_rig_node --bench-library S`: the bare library (Simulation steps)
     and the library with the acquisition (blocks assembled, not published);
  2. the node for S simulated seconds, free running, with an rclpy
     subscriber (SensorDataQoS, on another core) taking both sensor streams,
     so every block is serialized and sent.
Prints one line per preset and a table; exits non-zero only on errors (the
targets are reported, not enforced: the machine is shared).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
NODE = Path(os.environ.get("ROTOR_RIG_NODE", REPO / "target" / "release" / "rotor_rig_node"))
TARGETS = {"sfd": 60.0, "defect": 35.0}
MAX_COST = 0.15


def pin(core: int | None) -> list[str]:
    return ["taskset", "-c", str(core)] if core is not None else []


EXTRA: list[str] = []   # extra `-p NAME:=VALUE` for every run (--param)


def bare(preset: str, seconds: float, core: int | None) -> tuple[float, float]:
    out = subprocess.run(pin(core) + [str(NODE), "--bench-library", str(seconds), "--ros-args", "-p",
                                      f"preset:={preset}", *EXTRA], check=True, capture_output=True,
                         text=True).stdout
    rtf = dict(re.findall(r"BENCH (\w+) .*real_time_factor=([\d.]+)", out))
    return float(rtf["bare"]), float(rtf["acquisition"])


def node_run(preset: str, seconds: float, core: int | None, sub_core: int | None, subscribe: bool):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from rotor_rig_msgs.msg import SampleBlock

    if sub_core is not None:
        os.sched_setaffinity(0, {sub_core})
    received = {"displacement": 0, "acceleration": 0}
    stop = threading.Event()
    rclpy.init()
    node = rclpy.create_node("rotor_rig_bench")
    if subscribe:
        for topic in received:
            node.create_subscription(SampleBlock, f"/rig/{topic}",
                                     lambda m, t=topic: received.__setitem__(t, received[t] + 1),
                                     qos_profile_sensor_data)
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def spin():
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    # Wait until the subscriptions are matched before starting the run, so
    # that the node publishes to a reader from its first block.
    args = pin(core) + [str(NODE), "--sim-duration-s", str(seconds), "--ros-args", "-p", f"preset:={preset}",
                        "-p", "real_time_factor:=0.0", "-p", "node.status_period_s:=1000.0", *EXTRA]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=600)
    stop.set()
    spinner.join(timeout=5)
    node.destroy_node()
    rclpy.shutdown()
    final = re.search(r"FINAL (.*)", proc.stdout)
    if proc.returncode != 0 or not final:
        raise RuntimeError(f"node failed ({proc.returncode}): {proc.stdout[-2000:]} {proc.stderr[-2000:]}")
    values = dict(kv.split("=") for kv in final.group(1).split())
    return float(values["real_time_factor"]), values, received


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run")
    p.add_argument("--preset", action="append", default=None)
    p.add_argument("--no-subscriber", action="store_true", help="publish to nobody")
    p.add_argument("--repeat", type=int, default=3,
                   help="runs of each kind, alternating; the best is kept (the machine is shared)")
    p.add_argument("--param", action="append", default=[], metavar="NAME:=VALUE",
                   help="extra parameter for every run, e.g. sensors.kind:=ideal")
    args = p.parse_args()
    for kv in args.param:
        EXTRA.extend(["-p", kv])
    cores = sorted(os.sched_getaffinity(0))
    core, sub_core = (cores[0], cores[1]) if len(cores) >= 2 else (None, None)
    rows = []
    for preset in args.preset or ["sfd", "defect"]:
        best_b = best_acq = best_n = 0.0
        values, received = {}, {}
        for _ in range(max(1, args.repeat)):
            b, acq = bare(preset, args.seconds, core)
            n, v, r = node_run(preset, args.seconds, core, sub_core, not args.no_subscriber)
            best_b, best_acq = max(best_b, b), max(best_acq, acq)
            if n > best_n:
                best_n, values, received = n, v, r
        b, acq, n = best_b, best_acq, best_n
        cost = 1.0 - n / b
        rows.append((preset, b, acq, n, cost, values, received))
        print(f"bench {preset} (best of {args.repeat}): bare {b:.1f}x, library+acquisition {acq:.1f}x, node {n:.1f}x "
              f"(publishing costs {100 * cost:.1f} % of the bare speed); blocks published "
              f"{values['displacement_blocks']}+{values['acceleration_blocks']}, received "
              f"{received['displacement']}+{received['acceleration']}, time in publish() "
              f"{values['publish_wall_s']} s of {values['wall_s']} s",
              flush=True)
    print()
    print(f"{'preset':8} {'bare':>8} {'+acq':>8} {'node':>8} {'cost':>7} {'target':>8}  verdict")
    for preset, b, acq, n, cost, _, _ in rows:
        target = TARGETS.get(preset, 0.0)
        verdict = "ok" if n >= target and cost <= MAX_COST else "BELOW TARGET"
        print(f"{preset:8} {b:7.1f}x {acq:7.1f}x {n:7.1f}x {100 * cost:6.1f}% {target:7.0f}x  {verdict}")
    print(f"(one core for the simulation: {core if core is not None else 'any'}; subscriber on "
          f"{sub_core if sub_core is not None else 'any'}; {args.seconds} s simulated per run; "
          f"targets: node >= target and cost <= {100 * MAX_COST:.0f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
