#!/usr/bin/env python3
"""A reference bearing-fault detector for the rotor rig, as a diagnosis
engineer would write it (rclpy, NumPy, SciPy).

It listens to what a real rig gives: one housing accelerometer channel
(``/rig/acceleration``) and the shaft speeds (``/rig/state``); never
``/rig/truth``. Twice a second of sample time it looks at the last
``window_s`` seconds of the channel:

1. the band: the maximum of the spectral kurtosis over short-time Fourier
   transforms of 64, 128 and 256 samples (the kurtogram's idea, Antoni
   2007, at three levels), a band of ``band_hz`` around it;
2. the squared envelope spectrum of the signal filtered to that band
   (Butterworth, zero phase; Hilbert envelope squared);
3. the lines a defect would make at the present speeds, from the bearing's
   geometry (PHYSICS.md section 3): inner fi = Nb |fL - fc|, outer
   fo = Nb |fH - fc|, roller 2 fs, fc = (ri fL + ro fH)/(ri + ro),
   fs = ri ro |fH - fL| / ((ri + ro) rr);
4. each line's height: the spectrum's largest value within ``tolerance``
   of the line, over the RMS of the spectrum between 5 Hz and 1 kHz (dB);
5. each location's score: the lower of the heights of its line and of its
   second harmonic (``harmonics`` = 2 lines of the series);
6. a fault when the highest score reaches ``threshold_db``, at that score's
   location.

Why a series and not the line alone: a healthy rig has lines of its own at
fo and fi. The load that rotates with a rotor's unbalance is fixed in that
rotor's ring, so the rollers pass it at that ring's defect rate (the HP
unbalance at fo = Nb |fH - fc|, the LP unbalance at fi); the contact's
stiffness breathes there (varying compliance). That modulation is smooth
over the loaded arc, so its envelope spectrum is nearly one line; a local
defect strikes each roller briefly, and its impacts make a series of
harmonics (README, "The reference detector", has the measurements).

It publishes ``rotor_rig_msgs/FaultReport`` on ``/rig/fault_reports``
(reliable), stamped with the newest sample's time. Parameters (``-p
NAME:=VALUE``): ``channel`` (``lp_rear_y``), ``rollers`` (8),
``inner_radius`` (0.058), ``outer_radius`` (0.066), ``window_s`` (2.0),
``period_s`` (0.5), ``band_hz`` (2000.0), ``tolerance`` (0.02),
``harmonics`` (2), ``threshold_db`` (10.0), ``name`` (``reference``).

Run it with ``use_sim_time`` when the rig runs on simulated time
(``rotor-rig evaluate`` passes ``--ros-args -p use_sim_time:=true``).
"""

from __future__ import annotations

import math
import sys

import numpy as np
import rclpy
import rclpy.executors
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rotor_rig_msgs.msg import FaultReport, RigState, SampleBlock
from scipy import signal

LOCATIONS = (
    ("inner", FaultReport.LOCATION_INNER),
    ("outer", FaultReport.LOCATION_OUTER),
    ("roller", FaultReport.LOCATION_ROLLER),
)


def defect_lines(lp_rad_s: float, hp_rad_s: float, rollers: int, ri: float, ro: float) -> dict[str, float]:
    """fi, fo and 2 fs [Hz] at the given shaft speeds (PHYSICS.md section 3)."""
    fl, fh = lp_rad_s / (2 * math.pi), hp_rad_s / (2 * math.pi)
    fc = (ri * fl + ro * fh) / (ri + ro)
    rr = 0.5 * (ro - ri)
    fs = ri * ro * abs(fh - fl) / ((ri + ro) * rr)
    return {"inner": rollers * abs(fl - fc), "outer": rollers * abs(fh - fc), "roller": 2 * fs}


def sk_band(x: np.ndarray, fs: float, band_hz: float) -> tuple[float, float]:
    """The band of width ``band_hz`` around the spectral-kurtosis maximum."""
    best, centre = -np.inf, fs / 4
    for n in (64, 128, 256):
        f, _, z = signal.stft(x, fs=fs, nperseg=n, noverlap=3 * n // 4, boundary=None, padded=False)
        p = np.abs(z) ** 2
        sk = np.mean(p**2, axis=1) / np.maximum(np.mean(p, axis=1) ** 2, 1e-300) - 2.0
        usable = (f > band_hz / 2 + 50.0) & (f < 0.45 * fs - band_hz / 2)
        if not np.any(usable):
            continue
        i = np.argmax(np.where(usable, sk, -np.inf))
        if sk[i] > best:
            best, centre = sk[i], f[i]
    return centre - band_hz / 2, centre + band_hz / 2


def squared_envelope_spectrum(x: np.ndarray, fs: float, band: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and magnitude of the squared envelope of ``x`` in ``band``."""
    sos = signal.butter(4, band, btype="bandpass", fs=fs, output="sos")
    y = signal.sosfiltfilt(sos, x)
    env = np.abs(signal.hilbert(y)) ** 2
    env -= env.mean()
    spec = np.abs(np.fft.rfft(env * np.hanning(len(env))))
    return np.fft.rfftfreq(len(env), 1.0 / fs), spec


def line_height_db(freqs: np.ndarray, spec: np.ndarray, line: float, tolerance: float) -> float:
    """Height of ``line`` over the spectrum's floor, dB: its largest value
    within ``tolerance`` (relative) of the line over the RMS of the
    spectrum between 5 Hz and 1 kHz."""
    window = np.abs(freqs - line) <= max(tolerance * line, 1.5 * (freqs[1] - freqs[0]))
    floor_band = (freqs > 5.0) & (freqs < 1000.0)
    if not np.any(window) or not np.any(floor_band):
        return 0.0
    floor = math.sqrt(float(np.mean(spec[floor_band] ** 2)))
    if floor <= 0.0:
        return 0.0
    return 20.0 * math.log10(max(float(np.max(spec[window])), 1e-300) / floor)


def series_height_db(freqs: np.ndarray, spec: np.ndarray, line: float, harmonics: int, tolerance: float) -> float:
    """The lowest height of the series ``line``, 2 ``line``, ... (``harmonics``
    lines): the whole series must stand over the floor, not the line alone."""
    return min(line_height_db(freqs, spec, n * line, tolerance) for n in range(1, max(1, harmonics) + 1))


class ReferenceDetector(Node):
    def __init__(self) -> None:
        super().__init__("reference_detector")
        p = {
            "channel": "lp_rear_y", "rollers": 8, "inner_radius": 0.058, "outer_radius": 0.066,
            "window_s": 2.0, "period_s": 0.5, "band_hz": 2000.0, "tolerance": 0.02,
            "harmonics": 2, "threshold_db": 10.0, "name": "reference",
        }
        for k, v in p.items():
            self.declare_parameter(k, v)
        self.cfg = {k: self.get_parameter(k).value for k in p}
        self.samples = np.zeros(0)
        self.next_stamp_ns: int | None = None   # the sample expected next (gap check)
        self.next_report_ns: int | None = None
        self.speeds: tuple[float, float] | None = None
        self.pub = self.create_publisher(
            FaultReport, "/rig/fault_reports", QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        # Best effort as the rig offers it, with room for 10 s of blocks while a
        # report is being computed.
        blocks_qos = QoSProfile(depth=500, reliability=ReliabilityPolicy.BEST_EFFORT)
        self.create_subscription(SampleBlock, "/rig/acceleration", self.on_block, blocks_qos)
        self.create_subscription(RigState, "/rig/state", self.on_state, 10)

    def on_state(self, msg: RigState) -> None:
        self.speeds = (msg.lp_speed_rad_s, msg.hp_speed_rad_s)

    def on_block(self, msg: SampleBlock) -> None:
        names = list(msg.channel_names)
        c = names.index(self.cfg["channel"]) if self.cfg["channel"] in names else 0
        n = msg.samples_per_channel
        fs = msg.sample_rate_hz
        block = np.asarray(msg.data[c * n:(c + 1) * n], dtype=float)
        stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if self.next_stamp_ns is not None and abs(stamp_ns - self.next_stamp_ns) > 1e9 / fs:
            self.samples = np.zeros(0)   # a lost block: start the window again
        self.next_stamp_ns = stamp_ns + round(n * 1e9 / fs)
        keep = int(self.cfg["window_s"] * fs)
        self.samples = np.concatenate([self.samples, block])[-keep:]
        newest_ns = stamp_ns + round((n - 1) * 1e9 / fs)
        period_ns = round(self.cfg["period_s"] * 1e9)
        if self.next_report_ns is None:
            self.next_report_ns = (newest_ns // period_ns + 1) * period_ns
        if newest_ns >= self.next_report_ns:
            self.report(newest_ns, fs, keep)
            self.next_report_ns = (newest_ns // period_ns + 1) * period_ns

    def report(self, newest_ns: int, fs: float, keep: int) -> None:
        out = FaultReport()
        out.header.stamp.sec, out.header.stamp.nanosec = divmod(newest_ns, 1_000_000_000)
        out.header.frame_id = "reference_detector"
        out.detector = self.cfg["name"]
        out.fault, out.location, out.frequency_hz, out.confidence = False, FaultReport.LOCATION_UNKNOWN, math.nan, 0.0
        if len(self.samples) >= keep and self.speeds is not None:
            x = self.samples - self.samples.mean()
            band = sk_band(x, fs, self.cfg["band_hz"])
            freqs, spec = squared_envelope_spectrum(x, fs, band)
            lines = defect_lines(*self.speeds, self.cfg["rollers"], self.cfg["inner_radius"], self.cfg["outer_radius"])
            heights = {k: series_height_db(freqs, spec, f, self.cfg["harmonics"], self.cfg["tolerance"])
                       for k, f in lines.items()}
            name, code = max(LOCATIONS, key=lambda loc: heights[loc[0]])
            h = heights[name]
            if h >= self.cfg["threshold_db"]:
                out.fault, out.location, out.frequency_hz = True, code, lines[name]
            # 0.5 at the threshold, towards 1 at 20 dB more.
            out.confidence = float(min(1.0, max(0.0, 0.5 + (h - self.cfg["threshold_db"]) / 40.0)))
            self.get_logger().debug(f"band {band[0]:.0f}-{band[1]:.0f} Hz, heights {heights}")
        self.pub.publish(out)


def main(argv: list[str] | None = None) -> int:
    rclpy.init(args=argv if argv is not None else sys.argv)
    node = ReferenceDetector()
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
