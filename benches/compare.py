#!/usr/bin/env python3
"""The rig's speed figures and their targets, all measured in one run.

    pip install numpy scipy          # the only Python packages it needs
    python3 benches/compare.py       # from anywhere; about 4 minutes

The machine this runs on is usually shared, so a figure means something only
next to the others of the same run: every row below comes from this one
invocation, and the ratios are taken between numbers measured minutes apart.

What it does, in order:

1. builds what it times, one cargo command at a time, release only:
   `cargo build --release -p rotor-rig` (the CLI), `cargo build --release
   -p rotor_rig` (the ROS 2 node) and `cargo bench -p rotor-session
   --bench rig --no-run` (the criterion benchmarks, crates/session/benches/
   rig.rs). A program that does not build gets a "not built" row and the
   rest still runs; a binary left over from an earlier build is never used.
2. on one core (`taskset -c 0`):
   - the criterion benchmarks `rhs/*` (one evaluation of the equations of
     motion), `rk4_0.1_simulated_s/*` (RK4 at the preset's own step) and
     `session_0.1_simulated_s/*` (the session's step loop,
     `RigSession::advance`, with the preset's realistic sensors and a sink
     that drops the messages: the library as the node and the recorder run
     it, without DDS or a bag), for presets `defect` and `sfd`; a factor
     "x real time" is simulated seconds per wall second;
   - the NumPy/SciPy baseline, benches/numpy_baseline.py: an independent
     implementation of the same equations (right-hand side and fixed-step
     RK4) as a researcher would first write it; the Rust/NumPy ratios of
     the right-hand side and of RK4 come from it;
   - `rotor-rig record --scenario fault_onset` (6 s simulated into an MCAP
     bag of the node's topics): simulated seconds over the process's wall
     seconds, the median of 5 runs with their range;
   - the node running free, `rotor_rig_node --sim-duration-s S --ros-args
     -p real_time_factor:=0 -p preset:=P`, inside `unshare -n` with only the
     loopback up (no DDS traffic leaves the machine; needs root): the
     `real_time_factor` of its `FINAL` line, nobody subscribed, the median
     of 5 runs with their range (a run lasts a fraction of a second of wall
     time on a machine shared with others);
3. on two cores (`taskset -c 0,1`): the 400-point up+down sweep of preset
   `defect`, `rotor-rig sweep --preset defect --from 550 --to 900 --step
   0.87719298 --direction both` (the two directions run on two threads):
   wall seconds and the number of points that did not settle; with
   `--baseline-rig OLD` the same sweep of another `rotor-rig` binary too.

Then it prints every figure next to its target (RK4 >= 60x, library with
sensors >= 40x, record >= 35x, node >= 40x, sweep <= 8 s with <= 58
unsettled of 800) and the NumPy ratios. Targets are reported, not enforced:
the exit status is non-zero only if something that built failed to run.

Options: --skip-build (time the binaries the last build left, unchecked;
the bench is still brought up to date), --node-seconds S
(simulated seconds of each node run, default 10), --baseline-rig PATH.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
RELEASE = os.path.join(REPO, "target", "release")
PRESETS = ["defect", "sfd"]
DT = 1.0 / 51200.0  # the presets' step, config/*.yaml solver.time_step
ONE_CORE = ["taskset", "-c", "0"]
TWO_CORES = ["taskset", "-c", "0,1"]
SWEEP = ["sweep", "--preset", "defect", "--from", "550", "--to", "900",
         "--step", "0.87719298", "--direction", "both"]
SINGLE_CORE_BENCHES = r"^(rhs|rk4_0\.1_simulated_s|session_0\.1_simulated_s)/"
CHUNK_S = 0.1  # simulated seconds per iteration of the rk4 and session benches


def log(msg):
    print(f"compare.py: {msg}", file=sys.stderr, flush=True)


def cargo(args):
    """Run one cargo command from the repository root; (ok, stdout)."""
    log("cargo " + " ".join(args))
    r = subprocess.run(["cargo", *args], cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0:
        tail = "\n".join(r.stderr.strip().splitlines()[-15:])
        log(f"cargo {' '.join(args)} failed:\n{tail}")
    return r.returncode == 0, r.stdout


def build(skip):
    """Build the CLI, the node and the bench; the paths of those that built."""
    built = {}
    bins = {"rotor-rig": ("rotor-rig", "rotor-rig"),
            "rotor_rig_node": ("rotor_rig", "rotor_rig_node")}
    for key, (package, binary) in bins.items():
        path = os.path.join(RELEASE, binary)
        if skip:
            built[key] = path if os.access(path, os.X_OK) else None
        else:
            ok, _ = cargo(["build", "--release", "-p", package, "--bin", binary])
            built[key] = path if ok else None
    # Up to date after a build, so cheap with --skip-build too; it names the executable.
    ok, out = cargo(["bench", "-p", "rotor-session", "--bench", "rig", "--no-run",
                     "--message-format=json"])
    built["bench"] = None
    if ok:
        for line in out.splitlines():
            try:
                msg = json.loads(line)
            except ValueError:
                continue
            target = msg.get("target", {})
            if (msg.get("reason") == "compiler-artifact" and "bench" in target.get("kind", [])
                    and target.get("name") == "rig" and msg.get("executable")):
                built["bench"] = msg["executable"]
    return built


def criterion(exe):
    """The single-core criterion benches, pinned: id -> ns per iteration."""
    log("criterion benches on core 0 (about 1.5 min)")
    out = subprocess.run(ONE_CORE + [exe, "--bench", "--output-format", "bencher",
                                     SINGLE_CORE_BENCHES],
                         cwd=REPO, check=True, capture_output=True, text=True).stdout
    results = {}
    for m in re.finditer(r"^test (\S+)\s+\.\.\. bench:\s+([\d,]+) ns/iter", out, re.M):
        results[m.group(1)] = float(m.group(2).replace(",", ""))
    return results


def numpy_baseline(preset):
    log(f"NumPy baseline, {preset}, on core 0")
    out = subprocess.run(
        ONE_CORE + [sys.executable, os.path.join(HERE, "numpy_baseline.py"), "--preset", preset,
                    "--dt", str(DT), "--sim-seconds", "0.05", "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


REPEATS = 5  # runs of each whole-program figure; the median is reported


def spread(values):
    """'median (min-max of n)' of a list of factors."""
    v = sorted(values)
    return f"{v[len(v) // 2]:.1f}x real time ({v[0]:.1f}-{v[-1]:.1f}, {len(v)} runs)"


def record(rig, tmp):
    """`rotor-rig record --scenario fault_onset` on core 0: x real time of
    each of REPEATS runs (one run lasts a fraction of a second, so a single
    one is at the mercy of the machine's neighbours)."""
    log(f"rotor-rig record --scenario fault_onset, on core 0, {REPEATS} runs")
    factors = []
    for i in range(REPEATS):
        bag = os.path.join(tmp, f"bag{i}")
        t0 = time.perf_counter()
        r = subprocess.run(ONE_CORE + [rig, "record", "--scenario", "fault_onset", "--out", bag],
                           capture_output=True, text=True, check=True)
        wall = time.perf_counter() - t0
        m = re.search(r"([\d.]+) s simulated", r.stdout)
        sim = float(m.group(1)) if m else 6.0  # fault_onset's duration
        factors.append(sim / wall)
        shutil.rmtree(bag, ignore_errors=True)
    return factors


def node(exe, preset, seconds):
    """The node running free in a private network namespace: its FINAL
    factors over REPEATS runs."""
    return [node_once(exe, preset, seconds) for _ in range(REPEATS)]


def node_once(exe, preset, seconds):
    """One free run of the node in a private network namespace: its FINAL factor."""
    log(f"rotor_rig_node {preset}, {seconds} s simulated, on core 0, in unshare -n")
    script = ('ip link set lo up && exec taskset -c 0 "$0" --sim-duration-s "$1" '
              '--ros-args -p real_time_factor:=0 -p preset:="$2"')
    r = subprocess.run(["unshare", "-n", "sh", "-c", script, exe, str(seconds), preset],
                       capture_output=True, text=True, timeout=600 + 60 * seconds)
    m = re.search(r"^FINAL .*real_time_factor=([\d.]+)", r.stdout, re.M)
    if r.returncode != 0 or not m:
        tail = "\n".join((r.stdout + r.stderr).strip().splitlines()[-5:])
        raise RuntimeError(f"node {preset}: exit {r.returncode}, no FINAL line:\n{tail}")
    return float(m.group(1))


def sweep(rig, tmp):
    """The 400-point up+down sweep on two cores: (wall s, unsettled, points)."""
    log(f"{os.path.basename(rig)} {' '.join(SWEEP)}, on cores 0,1")
    out = os.path.join(tmp, "sweep.csv")
    t0 = time.perf_counter()
    r = subprocess.run(TWO_CORES + [rig, *SWEEP, "--out", out], capture_output=True, text=True,
                       check=True)
    wall = time.perf_counter() - t0
    m = re.search(r"(\d+) points to .*\((\d+) did not settle", r.stderr)
    points, unsettled = (int(m.group(1)), int(m.group(2))) if m else (None, None)
    return wall, unsettled, points


class Table:
    def __init__(self, *headers):
        self.headers = headers
        self.rows = []

    def add(self, *cells, ok=None):
        cells = list(cells) + [""] * (len(self.headers) - len(cells))
        if ok is not None:
            cells[-1] = f"{cells[-1]}  {'ok' if ok else 'MISSED'}"
        self.rows.append(cells)

    def print(self, title):
        """First column left-aligned, the figures right-aligned, the target left."""
        print(f"\n{title}")
        rows = [list(self.headers)] + self.rows
        widths = [max(len(r[i]) for r in rows) for i in range(len(self.headers))]
        for r in rows:
            cells = [r[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(r[1:], widths[1:])]
            if len(self.headers) > 2:
                cells[-1] = r[-1].ljust(widths[-1])
            print("  ".join(cells).rstrip())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-build", action="store_true")
    ap.add_argument("--node-seconds", type=float, default=10.0)
    ap.add_argument("--baseline-rig", help="another rotor-rig binary to time the same sweep with")
    args = ap.parse_args()
    for tool in ["taskset", "unshare"]:
        if shutil.which(tool) is None:
            sys.exit(f"compare.py: needs `{tool}` (util-linux)")

    built = build(args.skip_build)
    failed = False
    targets = Table("measure", "figure", "target")
    ratios = Table("measure", "Rust vs NumPy")
    with tempfile.TemporaryDirectory(prefix="rotor-rig-compare-") as tmp:
        bench = criterion(built["bench"]) if built["bench"] else {}
        py = {p: numpy_baseline(p) for p in PRESETS}
        for p in PRESETS:
            rhs = bench.get(f"rhs/{p}")
            if rhs:
                targets.add(f"rhs {p} (1 core)", f"{rhs:.1f} ns")
                ratios.add(f"rhs {p}: NumPy {py[p]['rhs_ns'] / 1e3:.1f} us",
                           f"{py[p]['rhs_ns'] / rhs:.0f}x faster")
        three = bench.get("rhs/sfd_three_dampers")
        if three:
            targets.add("rhs sfd, three SFDs on (1 core)", f"{three:.1f} ns")
        for p in PRESETS:
            ns = bench.get(f"rk4_0.1_simulated_s/{p}")
            if ns:
                rtf = CHUNK_S / (ns * 1e-9)
                targets.add(f"RK4 {p} (1 core)", f"{rtf:.1f}x real time", ">= 60x", ok=rtf >= 60)
                np_rtf = py[p]["sim_seconds_per_wall_second"]
                ratios.add(f"RK4 {p}: NumPy {np_rtf:.3f}x real time", f"{rtf / np_rtf:.0f}x faster")
            else:
                targets.add(f"RK4 {p} (1 core)", "not built", ">= 60x")
        for p in PRESETS:
            ns = bench.get(f"session_0.1_simulated_s/{p}")
            measure = f"library + realistic sensors {p} (1 core)"
            if ns:
                rtf = CHUNK_S / (ns * 1e-9)
                targets.add(measure, f"{rtf:.1f}x real time", ">= 40x", ok=rtf >= 40)
            else:
                targets.add(measure, "not built", ">= 40x")

        rig = built["rotor-rig"]
        if rig:
            try:
                runs = record(rig, tmp)
                rtf = sorted(runs)[len(runs) // 2]
                targets.add("rotor-rig record fault_onset (1 core)", spread(runs),
                            ">= 35x", ok=rtf >= 35)
            except subprocess.CalledProcessError as e:
                failed = True
                log(f"record failed: {e.stderr.strip()[-500:]}")
                targets.add("rotor-rig record fault_onset (1 core)", "failed", ">= 35x", ok=False)
        else:
            targets.add("rotor-rig record fault_onset (1 core)", "not built", ">= 35x")

        for p in PRESETS:
            measure = f"node FINAL {p}, free running (1 core)"
            if not built["rotor_rig_node"]:
                targets.add(measure, "not built", ">= 40x")
                continue
            try:
                runs = node(built["rotor_rig_node"], p, args.node_seconds)
                rtf = sorted(runs)[len(runs) // 2]
                targets.add(measure, spread(runs), ">= 40x", ok=rtf >= 40)
            except (RuntimeError, subprocess.TimeoutExpired) as e:
                failed = True
                log(str(e))
                targets.add(measure, "failed", ">= 40x", ok=False)

        measure = "sweep defect 400 pts up+down (2 cores)"
        if rig:
            try:
                wall, unsettled, points = sweep(rig, tmp)
                ok = wall <= 8.0 and unsettled is not None and unsettled <= 58
                targets.add(measure, f"{wall:.2f} s, {unsettled}/{points} unsettled",
                            "<= 8 s, <= 58 unsettled", ok=ok)
            except subprocess.CalledProcessError as e:
                failed = True
                log(f"sweep failed: {e.stderr.strip()[-500:]}")
                targets.add(measure, "failed", "<= 8 s, <= 58 unsettled", ok=False)
        else:
            targets.add(measure, "not built", "<= 8 s, <= 58 unsettled")
        if args.baseline_rig:
            wall, unsettled, points = sweep(args.baseline_rig, tmp)
            targets.add(f"  the same with {os.path.basename(args.baseline_rig)}",
                        f"{wall:.2f} s, {unsettled}/{points} unsettled")

    targets.print("Figures and targets (one run; targets reported, not enforced)")
    if ratios.rows:
        ratios.print("Against the NumPy/SciPy baseline (benches/numpy_baseline.py), same run, 1 core")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
