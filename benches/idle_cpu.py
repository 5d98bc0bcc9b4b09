#!/usr/bin/env python3
"""Where an idling node's CPU goes: CPU seconds per thread over a window.

    python3 benches/idle_cpu.py                       # target/release node, RTF 0.1
    python3 benches/idle_cpu.py --rtf 1.0 --seconds 20
    python3 benches/idle_cpu.py --node OTHER/rotor_rig_node   # another build
    python3 benches/idle_cpu.py --rtf 1.0 --param node.tick_period_s:=0.05

Starts `rotor_rig_node --ros-args -p real_time_factor:=RTF -p preset:=P`
inside `unshare -n` with only the loopback up (no DDS traffic leaves the
machine; needs root), lets it start for --settle seconds, then reads every
thread's time on a CPU (`/proc/PID/task/TID/schedstat`, nanoseconds) at
the start and the end of a window of --seconds, and prints the difference
per thread name (threads of one name summed) and in all, as a share of one
core. Nobody subscribes; with --rtf 0.1 the rig still simulates a tenth of
real time, which is part of the total.
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
NODE = os.path.join(REPO, "target", "release", "rotor_rig_node")


def threads(pid):
    """{tid: (name, ns on a CPU)} of process `pid` now."""
    out = {}
    base = f"/proc/{pid}/task"
    for tid in os.listdir(base):
        try:
            with open(f"{base}/{tid}/comm") as f:
                name = f.read().strip()
            with open(f"{base}/{tid}/schedstat") as f:
                ns = int(f.read().split()[0])
        except (FileNotFoundError, ProcessLookupError):
            continue  # the thread ended between the listing and the read
        out[tid] = (name, ns)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--node", default=NODE, help=f"the node binary (default {NODE})")
    ap.add_argument("--rtf", default="0.1", help="real_time_factor, with a decimal point")
    ap.add_argument("--preset", default="defect")
    ap.add_argument("--seconds", type=float, default=8.0, help="the measured window")
    ap.add_argument("--settle", type=float, default=3.0, help="start-up left out")
    ap.add_argument("--param", action="append", default=[], metavar="NAME:=VALUE",
                    help="one more node parameter (repeatable)")
    args = ap.parse_args()
    if "." not in args.rtf:
        sys.exit("idle_cpu.py: --rtf needs a decimal point (a ROS double)")
    if shutil.which("unshare") is None:
        sys.exit("idle_cpu.py: needs `unshare` (util-linux)")
    script = 'ip link set lo up && exec "$@"'
    cmd = ["unshare", "-n", "sh", "-c", script, "sh", args.node, "--ros-args",
           "-p", f"real_time_factor:={args.rtf}", "-p", f"preset:={args.preset}"]
    for p in args.param:
        cmd += ["-p", p]
    node = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(args.settle)
        if node.poll() is not None:
            sys.exit(f"idle_cpu.py: the node exited ({node.returncode}) during start-up")
        before = threads(node.pid)
        time.sleep(args.seconds)
        after = threads(node.pid)
    finally:
        node.terminate()
        node.wait(timeout=30)
    by_name = {}
    for tid, (name, ns) in after.items():
        spent = ns - before.get(tid, (name, 0))[1]
        by_name[name] = by_name.get(name, 0) + spent
    total = sum(by_name.values())
    for name, ns in sorted(by_name.items(), key=lambda kv: -kv[1]):
        print(f"{name:<20} {ns / 1e9:7.3f} s")
    print(f"{'in all':<20} {total / 1e9:7.3f} s in {args.seconds:g} s = "
          f"{100 * total / 1e9 / args.seconds:.2f} % of one core")


if __name__ == "__main__":
    main()
