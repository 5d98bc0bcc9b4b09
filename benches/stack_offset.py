#!/usr/bin/env python3
"""The step loop's speed against where its stack starts within a page.

    python3 benches/stack_offset.py [--exe A --exe B] [--preset sfd] [--out out/stack_offset]

Tests the 4K-aliasing hypothesis of issue 16: with ASLR off (`setarch -R`)
the initial stack moves by exactly the growth of the environment, so padding
the environment with a dummy variable in 16-byte steps walks the stack (and
the step loop's stage data on it) across one 4096-byte page, while the heap
(the rig's data) stays put. Each offset runs `step_loop PRESET STEPS
--warmup W` on one core (`--cpu`, default 0); the figure is the process's
CPU time per step (user + system, from wait4), which a machine shared with
other builds stretches far less than wall time. The offsets are visited in a
different order in every pass, and the CSV keeps every run; the PNG draws the
fastest run of each offset per executable (needs matplotlib:
benches/.venv/bin/pip install matplotlib). Several `--exe` are interleaved at
each offset (e.g. two release profiles of the same code).
"""
import argparse
import csv
import os
import random
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
STEP_LOOP = os.path.join(REPO, "target", "release", "examples", "step_loop")
PAD_VARIABLE = "ROTOR_RIG_BENCH_PAD"


def run_once(exe, preset, steps, warmup, pad, flags, cpu):
    """CPU seconds per step of one process with `pad` bytes of environment padding."""
    env = dict(os.environ)
    env[PAD_VARIABLE] = "x" * pad
    cmd = ["setarch", "-R", "taskset", "-c", str(cpu), exe, preset, str(steps),
           "--warmup", str(warmup)] + flags
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    out = proc.stdout.read().decode()
    proc.stdout.close()
    proc.stderr.close()
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0 or "real_time_factor=" not in out:
        sys.exit(f"stack_offset.py: {' '.join(cmd)} failed ({proc.returncode}): {out}")
    loop_wall = float(out.split("wall=")[1].split("s")[0])
    return usage.ru_utime + usage.ru_stime, wall, loop_wall


def plot(rows, exes, path, preset, steps):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for exe in exes:
        best = {}
        for r in rows:
            if r["exe"] == exe:
                ns = 1e9 * float(r["cpu_s"]) / steps
                best[int(r["offset_b"])] = min(ns, best.get(int(r["offset_b"]), ns))
        xs = sorted(best)
        ax.plot(xs, [best[x] for x in xs], ".-", ms=3, lw=0.6, label=os.path.relpath(exe, REPO))
    ax.set_xlabel("environment padding = stack shift, bytes (ASLR off)")
    ax.set_ylabel("CPU ns per step (fastest of the passes)")
    ax.set_title(f"step_loop {preset}: speed against the stack's start within a page")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--exe", action="append", help=f"step_loop executable(s) (default {STEP_LOOP})")
    ap.add_argument("--preset", default="sfd")
    ap.add_argument("--dampers", action="store_true")
    ap.add_argument("--heap", action="store_true", help="step_loop --heap: the rig on the heap")
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--warmup", type=int, default=25_600)
    ap.add_argument("--stride", type=int, default=16, help="bytes between offsets")
    ap.add_argument("--span", type=int, default=4096, help="bytes walked (one page)")
    ap.add_argument("--passes", type=int, default=2)
    ap.add_argument("--cpu", type=int, default=0, help="the core the runs are pinned to")
    ap.add_argument("--out", default=os.path.join(REPO, "out", "stack_offset"),
                    help="writes OUT.csv and OUT.png")
    args = ap.parse_args()
    exes = args.exe or [STEP_LOOP]
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    offsets = list(range(0, args.span, args.stride))
    flags = (["--dampers"] if args.dampers else []) + (["--heap"] if args.heap else [])
    rows = []
    rng = random.Random(16)
    for p in range(args.passes):
        order = offsets[:]
        rng.shuffle(order)
        for i, off in enumerate(order):
            for exe in (exes if i % 2 == 0 else exes[::-1]):
                cpu, wall, loop_wall = run_once(exe, args.preset, args.steps, args.warmup, off,
                                                flags, args.cpu)
                rows.append({"pass": p, "offset_b": off, "exe": exe, "cpu_s": f"{cpu:.4f}",
                             "process_wall_s": f"{wall:.4f}", "loop_wall_s": f"{loop_wall:.4f}"})
            print(f"stack_offset.py: pass {p + 1}/{args.passes}, {i + 1}/{len(order)}",
                  file=sys.stderr, flush=True)
    with open(args.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"stack_offset.py: wrote {args.out}.csv", file=sys.stderr)
    try:
        plot(rows, exes, args.out + ".png", args.preset, args.steps + args.warmup)
        print(f"stack_offset.py: wrote {args.out}.png", file=sys.stderr)
    except ImportError:
        print("stack_offset.py: no matplotlib, no PNG", file=sys.stderr)


if __name__ == "__main__":
    main()
