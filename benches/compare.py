#!/usr/bin/env python3
"""Run the Rust benchmarks and the NumPy/SciPy baseline in one go and print
speed as ratios measured in the same run (the machine is shared and noisy:
compare only numbers from one invocation).

    python3 benches/compare.py            # needs numpy and scipy

Prints: right-hand-side time per preset (Rust vs NumPy), simulated seconds
per wall second of RK4 at the default step (Rust vs NumPy), and the 400-point
up-and-down sweep of preset `defect` on 2 threads.
"""
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
DT = 1.0 / 51200.0  # the default step, config/*.yaml solver.time_step


def rust_benches():
    """criterion results in bencher format: name -> ns per iteration."""
    out = subprocess.run(
        ["cargo", "bench", "--bench", "rig", "--", "--output-format", "bencher"],
        cwd=REPO, check=True, capture_output=True, text=True,
    ).stdout
    results = {}
    for m in re.finditer(r"^test (\S+)\s+\.\.\. bench:\s+([\d,]+) ns/iter", out, re.M):
        results[m.group(1)] = float(m.group(2).replace(",", ""))
    return results


def numpy_baseline(preset):
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "numpy_baseline.py"), "--preset", preset,
         "--dt", str(DT), "--sim-seconds", "0.05", "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main():
    rust = rust_benches()
    print(f"{'measure':42} {'rust':>14} {'numpy':>14} {'ratio':>9}")
    for preset in ["defect", "sfd"]:
        py = numpy_baseline(preset)
        rhs = rust[f"rhs/{preset}"]
        print(f"{'rhs ' + preset + ' (ns per call)':42} {rhs:14.1f} {py['rhs_ns']:14.1f} "
              f"{py['rhs_ns'] / rhs:8.0f}x")
        # rk4 bench: 0.1 s of rig time per iteration.
        rk4_ns = rust[f"rk4_0.1_simulated_s/{preset}"]
        rust_rtf = 0.1 / (rk4_ns * 1e-9)
        py_rtf = py["sim_seconds_per_wall_second"]
        print(f"{'rk4 ' + preset + ' (sim s per wall s, 1 core)':42} {rust_rtf:14.1f} "
              f"{py_rtf:14.3f} {rust_rtf / py_rtf:8.0f}x")
    three = rust.get("rhs/sfd_three_dampers")
    if three:
        print(f"{'rhs sfd, three dampers on (ns per call)':42} {three:14.1f}")
    sweep = rust.get("sweep/defect_400_points_up_and_down")
    if sweep:
        print(f"{'400-point up+down sweep, defect (s, 2 threads)':42} {sweep * 1e-9:14.2f}")


if __name__ == "__main__":
    main()
