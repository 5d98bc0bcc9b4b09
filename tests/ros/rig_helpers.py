"""Helpers shared by the rclpy tests: collectors, stamps, spectra."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from rotor_rig_msgs.msg import RigState, RigTruth, SampleBlock

NS = "/rig"
NODE = "rotor_rig"
RATE = 25_600.0
BLOCK = 512

# The topic table and the channels of the default rig, from the built tool
# (`rotor-rig interface --json`, launch-scripts/rig_interface.py): the tests
# keep no list of their own.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "launch-scripts"))
import rig_interface  # noqa: E402

DISPLACEMENT_CHANNELS = rig_interface.channels("displacement")
ACCELERATION_CHANNELS = rig_interface.channels("acceleration")
_SUPPORT_CHANNELS = {f"{s}_{axis}" for s in rig_interface.table()["supports"] for axis in "xy"}
DISC_CHANNELS = [c for c in DISPLACEMENT_CHANNELS if c not in _SUPPORT_CHANNELS]

# Best effort like SensorDataQoS, with a deeper queue so that a busy test
# process loses fewer blocks while it analyses.
DEEP_SENSOR_QOS = QoSProfile(depth=500, reliability=ReliabilityPolicy.BEST_EFFORT,
                             history=HistoryPolicy.KEEP_LAST)
RELIABLE10 = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Collector:
    """Keeps every message of a topic (with its arrival order)."""

    def __init__(self, ros, msg_type, topic: str, qos):
        self.msgs = []
        self.sub = ros.node.create_subscription(msg_type, topic, self.msgs.append, qos)

    def __len__(self):
        return len(self.msgs)

    def clear(self):
        self.msgs.clear()

    def last(self):
        return self.msgs[-1] if self.msgs else None


def blocks(ros, topic: str = "displacement", ns: str = NS, qos=DEEP_SENSOR_QOS) -> Collector:
    return Collector(ros, SampleBlock, f"{ns}/{topic}", qos)


def states(ros, ns: str = NS) -> Collector:
    return Collector(ros, RigState, f"{ns}/state", RELIABLE10)


def truths(ros, ns: str = NS) -> Collector:
    """The ground truth (RigTruth; volatile reliable, which a transient-local
    publisher matches)."""
    return Collector(ros, RigTruth, f"{ns}/truth", RELIABLE10)


def first_defect(truth):
    """The truth's first defect, or None (a healthy bearing)."""
    return truth.defects[0] if len(truth.defects) else None


def block_period_ns(b) -> int:
    """Nanoseconds one block spans (exact for rates that divide 1e9 * n)."""
    return round(b.samples_per_channel * 1e9 / b.sample_rate_hz)


def contiguous_runs(msgs):
    """Split blocks (in arrival order) into runs whose stamps follow each
    other exactly (next stamp = this stamp + samples / rate)."""
    runs, cur = [], []
    for b in msgs:
        if cur and stamp_ns(b.header.stamp) - stamp_ns(cur[-1].header.stamp) == block_period_ns(cur[-1]):
            cur.append(b)
        else:
            if cur:
                runs.append(cur)
            cur = [b]
    if cur:
        runs.append(cur)
    return runs


def wait_contiguous(ros, collector: Collector, n_blocks: int, after_ns: int = 0, timeout: float = 120.0):
    """Wait for a run of n_blocks contiguous blocks all stamped at or after
    after_ns (sim or wall ns); return it."""
    found = []

    def ok():
        usable = [b for b in collector.msgs if stamp_ns(b.header.stamp) >= after_ns]
        for run in contiguous_runs(usable):
            if len(run) >= n_blocks:
                found[:] = run[-n_blocks:]
                return True
        return False

    assert ros.spin_until(ok, timeout=timeout), (
        f"no run of {n_blocks} contiguous blocks after {after_ns * 1e-9:.3f} s within {timeout} s "
        f"({len(collector.msgs)} blocks received, longest run "
        f"{max((len(r) for r in contiguous_runs(collector.msgs)), default=0)})")
    return found


def channel(run, name: str) -> np.ndarray:
    """Concatenate one channel over a run of blocks."""
    out = []
    for b in run:
        n = b.samples_per_channel
        c = list(b.channel_names).index(name)
        out.append(np.asarray(b.data[c * n:(c + 1) * n]))
    return np.concatenate(out)


def spectrum(x: np.ndarray, rate: float):
    """One-sided amplitude spectrum with a Hann window (a sinusoid of
    amplitude A shows as A at its bin)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    w = np.hanning(len(x))
    amp = np.abs(np.fft.rfft(x * w)) * 2.0 / w.sum()
    return np.fft.rfftfreq(len(x), 1.0 / rate), amp


def disc_spectrum(run):
    """Root of the summed power spectra of both discs' x and y."""
    rate = run[0].sample_rate_hz
    total = None
    f = None
    for name in DISC_CHANNELS:
        f, a = spectrum(channel(run, name), rate)
        total = a ** 2 if total is None else total + a ** 2
    return f, np.sqrt(total)


def top_lines(f, amp, n: int = 2, fmin: float = 1.0):
    """Frequencies of the n largest local maxima above fmin."""
    idx = [i for i in range(1, len(amp) - 1)
           if f[i] >= fmin and amp[i] >= amp[i - 1] and amp[i] >= amp[i + 1]]
    idx.sort(key=lambda i: -amp[i])
    return [float(f[i]) for i in idx[:n]]


def level_at(f, amp, f0: float) -> float:
    """Largest amplitude within one bin of f0."""
    df = f[1] - f[0]
    i = int(round(f0 / df))
    return float(amp[max(i - 1, 0):i + 2].max())


def line_frequencies(lp_rad_s: float, ratio: float, rollers: int = 8, ri: float = 0.058, ro: float = 0.066):
    fl = lp_rad_s / (2 * math.pi)
    fh = ratio * fl
    fc = (ri * fl + ro * fh) / (ri + ro)
    fi = rollers * abs(fl - fc)
    return {"fL": fl, "fH": fh, "fc": fc, "fi": fi, "2fi-fL": 2 * fi - fl}


def publish_when_matched(ros, publisher, msg, timeout: float = 30.0):
    assert ros.spin_until(lambda: publisher.get_subscription_count() > 0, timeout=timeout), \
        f"nobody subscribes to {publisher.topic_name}"
    publisher.publish(msg)


def latest_state(ros, collector: Collector, condition, timeout: float = 60.0):
    """Wait for a RigState satisfying condition; return it."""
    hit = []

    def ok():
        for s in reversed(collector.msgs):
            if condition(s):
                hit[:] = [s]
                return True
        return False

    assert ros.spin_until(ok, timeout=timeout), (
        f"no matching state within {timeout} s; last: {collector.last()}")
    return hit[0]


def now_ns() -> int:
    return time.time_ns()
