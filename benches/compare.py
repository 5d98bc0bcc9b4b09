#!/usr/bin/env python3
"""The rig's speed, as users run it, against the numba reference, run by run.

    python3 benches/compare.py            # from anywhere; 7 min quiet (6 runs, 2 builds)
    python3 benches/compare.py --quick    # a smoke test, 1.5 min quiet

The machine this runs on is usually shared and its speed drifts by up to 2x
within minutes, and one binary's speed depends on where the loader puts its
stack. So no figure is taken alone: every figure is measured as several
processes, and each process runs between two runs of the numba reference (an
independent implementation of the same equations, `numba_ref.py`, which
prints its own real-time factor), all on the same core: one chain numba,
rig, numba, rig, ..., numba. A process's ratio is its figure over the
geometric mean of the numba runs just before and just after it, so a drift
that is steady over the few seconds of the three cancels; each measurement
lasts about as long as a numba run (2-3 s) for the same reason. What is
reported is those ratios' median, min, max and max/min. The processes of
one figure differ in the size of their environment (a dummy variable
`ROTOR_RIG_BENCH_PAD` of 0 to 4 kB, which moves the initial stack) and every
second one runs with ASLR off (`setarch -R`), so a figure that only holds
for one stack placement shows as a wide max/min.

The figures (single-core ones under `taskset -c 0`, the sweep on `0,1`):

- RK4 of presets `defect` and `sfd` at the preset's step:
  `target/release/examples/step_loop PRESET STEPS --warmup 51200`
  (crates/model/examples/step_loop.rs), and `sfd` with its three dampers on
  (`--dampers`);
- the library with the preset's realistic sensors, blocks assembled and
  dropped: the `BENCH acquisition` line of `rotor_rig_node --bench-library S`;
- `rotor-rig record --scenario fault_onset` (6 s simulated into an MCAP bag),
  four processes back to back per measurement, simulated over their wall
  seconds;
- the node running free, nobody subscribed: the `FINAL` line of
  `rotor_rig_node --sim-duration-s S --ros-args -p real_time_factor:=0.0
  -p preset:=P`, inside `unshare -n` with only the loopback up (no DDS
  traffic leaves the machine; needs root);
- the 400-point up+down sweep of `defect` on two cores, `rotor-rig sweep
  --preset defect --from 550 --to 900 --step 0.87719298 --direction both`:
  its wall seconds times numba's factor (the target, wall <= 42 s / numba's
  factor, is then "<= 42") and its unsettled points;
- once per preset, the NumPy/SciPy baseline benches/numpy_baseline.py (RK4
  of the same equations as a researcher would first write it).

Targets (issue 16) are printed next to each figure, never enforced: the exit
status is non-zero only if something that built failed to run. The last
column, steal, is the share of the machine's CPU time that its hypervisor
took while the figure ran (/proc/stat): on a shared virtual machine, part
of a figure's noise that no code can remove.

Python packages: numba and numpy for the reference, numpy and scipy for the
NumPy baseline. By default the script makes its own venv, benches/.venv
(gitignored), with `pip install numba numpy scipy` the first time; `--python
EXE` uses another interpreter that has them.

Build: `cargo build --release -p rotor-rig -p rotor_rig` and `cargo build
--release -p rotor-model --example step_loop`, unless `--skip-build` (then
the binaries the last build left are timed, unchecked). `--release-dir DIR`
times another build's binaries. `--baseline-dir DIR` measures before and after
in one run: both builds run between the same two numba runs, their order
alternating, and the table gets the baseline's ratios and the per-run
speed-up (this build's figure over the baseline's, a sweep's wall time the
other way round).
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
RELEASE = os.path.join(REPO, "target", "release")
DEFAULT_NUMBA_REF = os.path.normpath(os.path.join(REPO, "..", "shared", "bench", "numba_ref.py"))
VENV = os.path.join(HERE, ".venv")
PRESETS = ["defect", "sfd"]
DT = 1.0 / 51200.0  # the presets' step, config/*.yaml solver.time_step
ONE_CORE = ["taskset", "-c", "0"]
TWO_CORES = ["taskset", "-c", "0,1"]
SWEEP = ["sweep", "--preset", "defect", "--from", "550", "--to", "900",
         "--step", "0.87719298", "--direction", "both"]
MAX_PAD = 4000  # bytes of the environment padding, the largest (not a whole page)
PAD_VARIABLE = "ROTOR_RIG_BENCH_PAD"


def log(msg):
    print(f"compare.py: {msg}", file=sys.stderr, flush=True)


def python_with_packages(explicit):
    """An interpreter with numba, numpy and scipy: --python, or benches/.venv (made once)."""
    if explicit:
        return explicit
    exe = os.path.join(VENV, "bin", "python")
    if not os.access(exe, os.X_OK):
        log(f"making {VENV} (pip install numba numpy scipy)")
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
        subprocess.run([exe, "-m", "pip", "install", "-q", "numba", "numpy", "scipy"], check=True)
    return exe


def build(skip):
    """Build what is timed; False if a build failed (what is left is timed anyway)."""
    if skip:
        return True
    ok = True
    for args in (["build", "--release", "-p", "rotor-rig", "--bin", "rotor-rig",
                  "-p", "rotor_rig", "--bin", "rotor_rig_node"],
                 ["build", "--release", "-p", "rotor-model", "--example", "step_loop"]):
        log("cargo " + " ".join(args))
        r = subprocess.run(["cargo", *args], cwd=REPO, capture_output=True, text=True)
        if r.returncode != 0:
            ok = False
            log("failed:\n" + "\n".join(r.stderr.strip().splitlines()[-15:]))
    return ok


def placement(index, count):
    """The environment padding (bytes) and ASLR switch of process `index` of `count`.

    The pads spread over 0..MAX_PAD and are not multiples of 64, so the
    processes' stacks start at different offsets within a page."""
    pad = 0 if count == 1 else round(index * MAX_PAD / (count - 1)) // 8 * 8
    return pad, index % 2 == 1


def environment(pad):
    env = dict(os.environ)
    # numba's compilation cache in the venv, not beside the reference script
    env.setdefault("NUMBA_CACHE_DIR", os.path.join(VENV, "numba-cache"))
    env[PAD_VARIABLE] = "x" * pad
    return env


def run(cmd, pad, aslr_off, timeout, cwd=None):
    """Run one timed process with its placement; (stdout+stderr, wall s)."""
    if aslr_off:
        cmd = ["setarch", "-R", *cmd]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=environment(pad), capture_output=True, text=True,
                       timeout=timeout, cwd=cwd)
    wall = time.perf_counter() - t0
    out = r.stdout + r.stderr
    if r.returncode != 0:
        tail = "\n".join(out.strip().splitlines()[-5:])
        raise RuntimeError(f"{' '.join(cmd[:6])}...: exit {r.returncode}\n{tail}")
    return out, wall


def factor(pattern, text, what):
    m = re.search(pattern, text, re.M)
    if not m:
        raise RuntimeError(f"{what}: no figure in its output:\n{text.strip()[-400:]}")
    return float(m.group(1))


class Figures:
    """How each figure is measured: a function (pad, aslr_off) -> value."""

    def __init__(self, quick, tmp, release, steps=None, seconds=None):
        self.quick = quick
        self.tmp = tmp
        self.step_loop = os.path.join(release, "examples", "step_loop")
        # Each measurement lasts about as long as a numba run's timed part
        # (10 s simulated at 3-4x: about 3 s), so that both see the same
        # stretch of the machine's drift: 8M steps (160 s simulated) take
        # 2.5-3 s at 55-65x, 100 s of the library or the node 3-4 s at 25-35x.
        self.steps = steps or (200_000 if quick else 8_000_000)
        self.seconds = seconds or (4.0 if quick else 100.0)  # simulated s, library and node
        self.records = 1 if quick else 4  # record processes per measurement (6 s each)
        self.rig = os.path.join(release, "rotor-rig")
        self.node = os.path.join(release, "rotor_rig_node")
        self.bags = 0
        self.unsettled = []  # "n/points" of each sweep run

    def rk4(self, preset, dampers=False):
        def measure(pad, aslr_off):
            cmd = ONE_CORE + [self.step_loop, preset, str(self.steps), "--warmup", "51200"]
            out, _ = run(cmd + (["--dampers"] if dampers else []), pad, aslr_off, 900)
            return factor(r"real_time_factor=([\d.]+)", out, "step_loop")
        return measure

    def library(self, preset):
        def measure(pad, aslr_off):
            cmd = ONE_CORE + [self.node, "--bench-library", str(self.seconds),
                              "--ros-args", "-p", f"preset:={preset}"]
            out, _ = run(cmd, pad, aslr_off, 900)
            return factor(r"^BENCH acquisition .*real_time_factor=([\d.]+)", out,
                          "--bench-library")
        return measure

    def record(self, pad, aslr_off):
        """`records` processes back to back: simulated s over their wall s."""
        simulated = wall = 0.0
        for _ in range(self.records):
            self.bags += 1
            bag = os.path.join(self.tmp, f"bag{self.bags}")
            cmd = ONE_CORE + [self.rig, "record", "--scenario", "fault_onset", "--out", bag]
            out, seconds = run(cmd, pad, aslr_off, 900)
            shutil.rmtree(bag, ignore_errors=True)
            simulated += factor(r"([\d.]+) s simulated", out, "record")
            wall += seconds
        return simulated / wall

    def node_final(self, preset):
        def measure(pad, aslr_off):
            inner = (["setarch", "-R"] if aslr_off else []) + [
                self.node, "--sim-duration-s", str(self.seconds), "--ros-args",
                "-p", "real_time_factor:=0.0", "-p", f"preset:={preset}"]
            script = 'ip link set lo up && exec taskset -c 0 "$@"'
            out, _ = run(["unshare", "-n", "sh", "-c", script, "sh", *inner], pad, False,
                         900)
            return factor(r"^FINAL .*real_time_factor=([\d.]+)", out, "node")
        return measure

    def sweep(self, pad, aslr_off):
        csv = os.path.join(self.tmp, "sweep.csv")
        out, wall = run(TWO_CORES + [self.rig, *SWEEP, "--out", csv], pad, aslr_off, 1800)
        m = re.search(r"(\d+) points to .*\((\d+) did not settle", out)
        self.unsettled.append(f"{m.group(2)}/{m.group(1)}" if m else "?")
        return wall


def numba_reference(python, script):
    def measure(pad, aslr_off):
        out, _ = run(ONE_CORE + [python, script], 0, False, 900)
        return float(out.strip().splitlines()[-1])
    return measure


def bracketed(name, measures, reference, count):
    """`count` measurements of each of `measures` (this build, and the baseline
    build with --baseline-dir), each between two numba runs.

    The runs form one chain, N0 M1 N1 M2 N2 ... Mn Nn: every measurement has a
    numba run just before and just after it, and its ratio is taken against
    the geometric mean of those two, so a machine that drifts during the
    figure (up to 2x within minutes here) cancels to first order instead of
    landing on one side of the pair. With two builds, both run between the
    same two numba runs, their order alternating, and with the same
    placement, so a placement that favours one binary shows as the spread of
    the speed-up. Returns (values, numba geometric mean) per measurement."""
    results = []
    before = reference(0, False)
    for i in range(count):
        pad, aslr_off = placement(i, count)
        log(f"{name}: {i + 1}/{count}, environment +{pad} B, "
            f"ASLR {'off' if aslr_off else 'on'}")
        order = range(len(measures)) if i % 2 == 0 else reversed(range(len(measures)))
        values = [None] * len(measures)
        for member in order:
            values[member] = measures[member](pad, aslr_off)
        after = reference(0, False)
        results.append((tuple(values), (before * after) ** 0.5))
        # Each process's own figure, so that a slow or fast one can be tied
        # to its placement afterwards.
        log(f"{name}: {i + 1}/{count}: numba {before:.3g} then {after:.3g}; "
            + ", ".join(f"{'this build' if k == 0 else 'baseline'} {v:.4g}"
                        for k, v in enumerate(values)))
        before = after
    return results


def cpu_times():
    """(steal, total) CPU time of the machine so far, in jiffies (/proc/stat's
    first line; guest time is counted inside user); None where there is none."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
        # user nice system idle iowait irq softirq steal
        v = [int(x) for x in fields[1:9]]
    except (OSError, ValueError):
        return None
    return (v[7], sum(v)) if fields[0] == "cpu" and len(v) == 8 else None


def steal_share(before, after):
    """The share of the machine's CPU time the hypervisor took between two
    `cpu_times()` (time its virtual CPUs wanted to run and could not): the
    part of the noise that is not this machine's own load."""
    if before is None or after is None or after[1] <= before[1]:
        return ""
    return f"{100 * (after[0] - before[0]) / (after[1] - before[1]):.1f}%"


def summary(values):
    v = sorted(values)
    return statistics.median(v), v[0], v[-1]


def numpy_baseline(python, preset, quick):
    out = subprocess.run(
        ONE_CORE + [python, os.path.join(HERE, "numpy_baseline.py"), "--preset", preset,
                    "--dt", str(DT), "--sim-seconds", "0.02" if quick else "0.05",
                    "--json"], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])["sim_seconds_per_wall_second"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="2 runs per figure (1 for the sweep), shorter runs: a smoke test")
    ap.add_argument("--pairs", type=int, help="runs per figure, each between two numba "
                    "runs (default 8, --quick 2)")
    ap.add_argument("--sweep-pairs", type=int, help="runs of the sweep (default 4, --quick 1)")
    ap.add_argument("--numba-ref", default=DEFAULT_NUMBA_REF,
                    help=f"the numba reference script (default {DEFAULT_NUMBA_REF})")
    ap.add_argument("--python", help="an interpreter with numba, numpy and scipy "
                    "(default: benches/.venv, made if missing)")
    ap.add_argument("--skip-build", action="store_true")
    ap.add_argument("--release-dir", help="time the binaries of another build instead "
                    "(its rotor-rig, rotor_rig_node, examples/step_loop; e.g. an older "
                    "release's target/release); implies --skip-build")
    ap.add_argument("--baseline-dir", help="also time another build's binaries in the same "
                    "run (before/after), both between the same two numba runs")
    ap.add_argument("--only", help="measure only the figures whose name contains this")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown too")
    ap.add_argument("--steps", type=int, help="RK4 steps per step_loop run (default 8000000, "
                    "--quick 200000)")
    ap.add_argument("--sim-seconds", type=float, help="simulated seconds per library and node "
                    "run (default 100.0, --quick 4.0)")
    args = ap.parse_args()
    for tool in ["taskset", "unshare", "setarch"]:
        if shutil.which(tool) is None:
            sys.exit(f"compare.py: needs `{tool}` (util-linux)")
    if not os.path.isfile(args.numba_ref):
        sys.exit(f"compare.py: no numba reference at {args.numba_ref} (--numba-ref PATH)")
    count = args.pairs or (2 if args.quick else 8)
    sweep_count = args.sweep_pairs or (1 if args.quick else 4)
    python = python_with_packages(args.python)
    built = build(args.skip_build or args.release_dir)
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    reference = numba_reference(python, args.numba_ref)
    log("numba reference: one run to fill its compilation cache")
    reference(0, False)
    run_cpu = cpu_times()

    failed = not built
    rows = []
    with tempfile.TemporaryDirectory(prefix="rotor-rig-compare-") as tmp:
        windows = (args.steps, args.sim_seconds)
        f = Figures(args.quick, tmp, args.release_dir or RELEASE, *windows)
        b = Figures(args.quick, tmp, args.baseline_dir, *windows) if args.baseline_dir else None
        plan = [(f"RK4 {p} (step_loop)", lambda g, p=p: g.rk4(p), ">= 12x numba", 12.0, count)
                for p in PRESETS]
        plan += [("RK4 sfd, three dampers on", lambda g: g.rk4("sfd", dampers=True),
                  ">= 1/2 of dampers off", None, count)]
        plan += [(f"library + realistic sensors {p}", lambda g, p=p: g.library(p), "", None,
                  count) for p in PRESETS]
        plan += [("record --scenario fault_onset", lambda g: g.record, ">= 7x numba", 7.0,
                  count)]
        plan += [(f"node FINAL {p}, free running", lambda g, p=p: g.node_final(p),
                  ">= 8x numba", 8.0, count) for p in PRESETS]
        plan += [("sweep 400 pts up+down, 2 cores", lambda g: g.sweep,
                  "<= 42 (wall s x numba)", 42.0, sweep_count)]
        results = {}
        compared = {}  # figure -> (baseline ratios, speed-ups), with --baseline-dir
        for name, figure_of, target, goal, n in plan:
            if args.only and args.only not in name:
                continue
            is_sweep = name.startswith("sweep")
            cpu_before = cpu_times()
            try:
                measures = [figure_of(f)] + ([figure_of(b)] if b else [])
                got = bracketed(name, measures, reference, n)
                results[name] = [(v[0], r) for v, r in got]
                if b:
                    compared[name] = (
                        [v[1] * r if is_sweep else v[1] / r for v, r in got],
                        [v[1] / v[0] if is_sweep else v[0] / v[1] for v, _ in got])
            except (RuntimeError, subprocess.TimeoutExpired, OSError) as e:
                failed = True
                log(f"{name} failed: {e}")
                rows.append((name, "failed", "", "", "", "", target,
                             steal_share(cpu_before, cpu_times())))
                continue
            got = results[name]
            ratios = [v * r if is_sweep else v / r for v, r in got]
            med, lo, hi = summary(ratios)
            fig, flo, fhi = summary([v for v, _ in got])
            unit = " s" if is_sweep else "x"
            verdict = ""
            if goal is not None:
                verdict = "ok" if (med <= goal if is_sweep else med >= goal) else "MISSED"
            if name.startswith("RK4 sfd, three"):
                off = results.get("RK4 sfd (step_loop)")
                if off:
                    half = 0.5 * summary([v / r for v, r in off])[0]
                    verdict = f"{'ok' if med >= half else 'MISSED'} (1/2 of off = {half:.2f})"
            extra = f", unsettled {' '.join(f.unsettled)}" if is_sweep else ""
            row = (name, f"{fig:.1f}{unit} ({flo:.1f}-{fhi:.1f}){extra}",
                   f"{statistics.median(r for _, r in got):.2f}x",
                   f"{med:.2f}", f"{lo:.2f}-{hi:.2f}", f"{hi / lo:.2f}",
                   f"{target} {verdict}".strip())
            if name in compared:
                base, gain = (summary(x) for x in compared[name])
                row = row[:6] + (f"{base[0]:.2f} ({base[1]:.2f}-{base[2]:.2f})",
                                 f"{gain[0]:.3f} ({gain[1]:.3f}-{gain[2]:.3f})") + row[6:]
            rows.append(row + (steal_share(cpu_before, cpu_times()),))
        baseline = []
        if not args.only:
            for p in PRESETS:
                log(f"NumPy baseline {p}")
                try:
                    baseline.append((p, numpy_baseline(python, p, args.quick)))
                except (subprocess.CalledProcessError, ValueError, KeyError) as e:
                    failed = True
                    log(f"NumPy baseline {p} failed: {e}")

    binaries = f" binaries of {args.release_dir}," if args.release_dir else ""
    if args.baseline_dir:
        binaries += (f" against the baseline binaries of {args.baseline_dir} (both between "
                     "the same two numba runs; speed-up = this build's figure / the "
                     "baseline's, the sweep's wall time inverted),")
    print(f"\nbenches/compare.py{' --quick' if args.quick else ''}, started {started},{binaries} "
          f"{count} runs per figure ({sweep_count} for the sweep), environment padded "
          f"0-{MAX_PAD} B, ASLR off in every second pair; ratio = figure / the geometric "
          "mean of the numba runs just before and after it (sweep: wall s x that mean). "
          "Targets reported, not enforced. steal = the share of the machine's CPU time "
          "its hypervisor took during the figure (/proc/stat); over the whole run "
          f"{steal_share(run_cpu, cpu_times()) or 'unknown'}.")
    headers = ("figure", "rig (median, min-max)", "numba", "ratio median", "ratio min-max",
               "max/min", "target", "steal")
    if args.baseline_dir:
        headers = headers[:6] + ("baseline ratio median (min-max)",
                                 "speed-up median (min-max)") + headers[6:]
        rows = [r if len(r) == len(headers) else r[:6] + ("", "") + r[6:] for r in rows]
    table = [headers] + rows
    widths = [max(len(r[i]) for r in table) for i in range(len(headers))]
    for r in table:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    if args.markdown:
        print()
        for i, r in enumerate(table):
            print("| " + " | ".join(r) + " |")
            if i == 0:
                print("|" + "---|" * len(r))
    for p, np_rtf in baseline:
        rk4 = results.get(f"RK4 {p} (step_loop)")
        vs = f", RK4 {summary([v for v, _ in rk4])[0] / np_rtf:.0f}x faster" if rk4 else ""
        print(f"NumPy/SciPy baseline {p}: {np_rtf:.3f}x real time{vs}")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
