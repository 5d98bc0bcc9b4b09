//! Computed order tracking and time-synchronous averaging: a signal taken
//! at a varying shaft speed resampled at equal increments of the shaft's
//! angle, so that what the shaft's turning drives (unbalance, gear mesh,
//! a defect on a ring that turns with it) stays at one order (cycles per
//! revolution) whatever the speed does (Fyfe & Munck, MSSP 11 (1997)
//! 187–205; Randall & Antoni, MSSP 25 (2011) 485–520, §2.2).
//!
//! The angle comes from a once-per-revolution pulse train (a keyphasor or
//! tachometer): revolution k at pulse time tk. Between pulses the
//! revolution count is a cubic Hermite through (tk, k) whose slope at each
//! pulse is that of the parabola through it and its two neighbours, so a
//! constant acceleration (a quadratic angle) is followed exactly, as
//! Fyfe & Munck's three-pulse quadratic fit does, and the curve is smooth
//! across pulses. The signal is then read at the instants of equal angle
//! by four-point cubic (Catmull–Rom) interpolation.

use super::band::BandAnalyzer;
use super::spectrum::{amplitude_spectrum, AnalysisError, Spectrum, Window};

/// The most pulses a [`ShaftAngle`] takes: an hour at 600 revolutions a
/// second.
pub const MAX_PULSES: usize = 2_160_000;
/// The most samples per revolution [`angular_resample`] makes.
pub const MAX_SAMPLES_PER_REV: usize = 4_096;
/// The most samples an [`AngularSignal`] holds (2^26, 512 MiB of f64).
pub const MAX_ANGULAR_SAMPLES: usize = 1 << 26;

/// Why order tracking refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrderError {
    /// Fewer pulses than a parabola needs, or more than [`MAX_PULSES`].
    #[error("{count} pulse times: order tracking needs 3 to {max}")]
    PulseCount {
        /// Pulses given.
        count: usize,
        /// [`MAX_PULSES`].
        max: usize,
    },
    /// Pulse times that are not finite and strictly increasing.
    #[error("pulse {index} at {time_s} s does not follow the previous one ({previous_s} s): pulse times must be finite and strictly increasing")]
    PulsesNotIncreasing {
        /// Index of the offending pulse.
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// The previous pulse's time, s.
        previous_s: f64,
    },
    /// A resampling density out of 2 …= [`MAX_SAMPLES_PER_REV`].
    #[error("{value} samples per revolution: must be 2 to {max}")]
    SamplesPerRev {
        /// Asked for.
        value: usize,
        /// [`MAX_SAMPLES_PER_REV`].
        max: usize,
    },
    /// The signal and the pulses share fewer than two whole revolutions,
    /// or the result would exceed [`MAX_ANGULAR_SAMPLES`].
    #[error("the signal ({start_s} … {end_s} s) and the pulses ({first_pulse_s} … {last_pulse_s} s) share {revolutions} whole revolutions: need 2 to {max_samples} samples' worth")]
    Overlap {
        /// The signal's first sample, s.
        start_s: f64,
        /// Its last sample, s.
        end_s: f64,
        /// The first pulse, s.
        first_pulse_s: f64,
        /// The last pulse, s.
        last_pulse_s: f64,
        /// Whole revolutions in common.
        revolutions: usize,
        /// [`MAX_ANGULAR_SAMPLES`].
        max_samples: usize,
    },
    /// The signal or its start time is unusable.
    #[error(transparent)]
    Signal(#[from] AnalysisError),
}

/// A shaft's revolution count as a function of time, from its pulses.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaftAngle {
    times: Vec<f64>,
    /// d(revolutions)/dt at each pulse, rev/s.
    slopes: Vec<f64>,
}

impl ShaftAngle {
    /// The angle of a shaft whose once-per-revolution pulses came at
    /// `pulse_times_s` (revolution 0 at the first).
    ///
    /// # Errors
    ///
    /// [`OrderError::PulseCount`], [`OrderError::PulsesNotIncreasing`].
    pub fn from_pulses(pulse_times_s: &[f64]) -> Result<Self, OrderError> {
        let n = pulse_times_s.len();
        if !(3..=MAX_PULSES).contains(&n) {
            return Err(OrderError::PulseCount {
                count: n,
                max: MAX_PULSES,
            });
        }
        for (i, w) in pulse_times_s.windows(2).enumerate() {
            // Written so that NaN fails.
            if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                return Err(OrderError::PulsesNotIncreasing {
                    index: i + 1,
                    time_s: w[1],
                    previous_s: w[0],
                });
            }
        }
        let t = pulse_times_s;
        // The slope at the middle of three pulses of the parabola through
        // them (exact for a quadratic), and at either end that of the
        // first or last three.
        let parabola_slope = |a: usize, at: usize| {
            let (h0, h1) = (t[a + 1] - t[a], t[a + 2] - t[a + 1]);
            let (s0, s1) = (1.0 / h0, 1.0 / h1);
            match at {
                0 => ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1),
                1 => (h1 * s0 + h0 * s1) / (h0 + h1),
                _ => ((2.0 * h1 + h0) * s1 - h1 * s0) / (h0 + h1),
            }
        };
        let slopes = (0..n)
            .map(|k| match k {
                0 => parabola_slope(0, 0),
                k if k == n - 1 => parabola_slope(n - 3, 2),
                k => parabola_slope(k - 1, 1),
            })
            .collect();
        Ok(Self {
            times: t.to_vec(),
            slopes,
        })
    }

    /// Whole revolutions between the first and the last pulse.
    pub fn revolutions(&self) -> usize {
        self.times.len() - 1
    }

    /// The time of the first pulse (revolution 0), s.
    pub fn first_pulse_s(&self) -> f64 {
        self.times[0]
    }

    /// The time of the last pulse, s.
    pub fn last_pulse_s(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The revolutions turned at time `t` (clamped to the pulses' span).
    pub fn revolutions_at(&self, t: f64) -> f64 {
        let last = self.revolutions();
        let t = t.clamp(self.times[0], self.times[last]);
        let k = self
            .times
            .partition_point(|&p| p <= t)
            .saturating_sub(1)
            .min(last - 1);
        let s = (t - self.times[k]) / (self.times[k + 1] - self.times[k]);
        self.hermite(k, s).0
    }

    /// The angle between two shafts, `faster` minus `slower` (say the HP
    /// and LP rotors, turning the same way): its own once-per-revolution
    /// instants, the times at which the difference of their revolution
    /// counts, from where it stands at the later first pulse, reaches each
    /// whole number. What turns with a shaft relative to the other (the
    /// rollers over an inter-shaft bearing's ring, whose line is locked to
    /// the difference of the two speeds) stays at one order of it, however
    /// each speed wanders.
    ///
    /// # Errors
    ///
    /// [`OrderError::PulseCount`] if the two share fewer than three turns
    /// of their difference; [`OrderError::PulsesNotIncreasing`] if the
    /// difference does not grow (the `faster` shaft is not faster).
    pub fn difference(faster: &Self, slower: &Self) -> Result<Self, OrderError> {
        let from = faster.first_pulse_s().max(slower.first_pulse_s());
        let to = faster.last_pulse_s().min(slower.last_pulse_s());
        let diff = |t: f64| faster.revolutions_at(t) - slower.revolutions_at(t);
        let origin = diff(from);
        // The faster shaft's pulses as a grid (each under a turn of the
        // difference), each crossing then found by bisection.
        let mut grid: Vec<f64> = faster
            .times
            .iter()
            .copied()
            .filter(|&t| t > from && t < to)
            .collect();
        grid.insert(0, from);
        grid.push(to);
        let mut pulses = vec![from];
        for w in grid.windows(2) {
            let (mut lo, mut hi) = (w[0], w[1]);
            let next = (pulses.len()) as f64;
            if diff(hi) - origin < next {
                continue;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if diff(mid) - origin < next {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            pulses.push(hi);
        }
        Self::from_pulses(&pulses)
    }

    /// Revolution count `k + p(s)` within segment `k` at fraction `s`, and
    /// its derivative in `s`.
    fn hermite(&self, k: usize, s: f64) -> (f64, f64) {
        let h = self.times[k + 1] - self.times[k];
        let (m0, m1) = (self.slopes[k] * h, self.slopes[k + 1] * h);
        let (s2, s3) = (s * s, s * s * s);
        let value = (-2.0 * s3 + 3.0 * s2) + m0 * (s3 - 2.0 * s2 + s) + m1 * (s3 - s2);
        let slope =
            (-6.0 * s2 + 6.0 * s) + m0 * (3.0 * s2 - 4.0 * s + 1.0) + m1 * (3.0 * s2 - 2.0 * s);
        (k as f64 + value, slope)
    }

    /// The time at which the shaft has turned `revolutions` (0 … the
    /// pulses' count − 1, clamped), s.
    pub fn time_at(&self, revolutions: f64) -> f64 {
        let last = self.revolutions();
        let r = revolutions.clamp(0.0, last as f64);
        let k = (r.floor() as usize).min(last - 1);
        let target = r - k as f64;
        // Newton from the linear guess, kept inside [0, 1] by bisection
        // (the cubic rises from 0 to 1 over the segment).
        let (mut lo, mut hi, mut s) = (0.0f64, 1.0f64, target);
        for _ in 0..50 {
            let (v, d) = self.hermite(k, s);
            let err = v - k as f64 - target;
            if err.abs() < 1e-13 {
                break;
            }
            if err > 0.0 {
                hi = s;
            } else {
                lo = s;
            }
            let newton = s - err / d;
            s = if d > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        self.times[k] + s * (self.times[k + 1] - self.times[k])
    }
}

/// A signal at equal increments of a shaft's angle.
#[derive(Debug, Clone, PartialEq)]
pub struct AngularSignal {
    /// The samples, `samples_per_rev` a revolution from the first whole
    /// revolution the signal covers.
    pub samples: Vec<f64>,
    /// Samples per revolution.
    pub samples_per_rev: usize,
    /// The revolution (counted from the first pulse) of the first sample.
    pub first_revolution: usize,
}

impl AngularSignal {
    /// Whole revolutions held.
    pub fn revolutions(&self) -> usize {
        self.samples.len() / self.samples_per_rev
    }

    /// Its amplitude spectrum over orders ([`Window::Hann`]): the
    /// [`Spectrum`]'s frequencies are orders (cycles per revolution), its
    /// bin 1/revolutions.
    ///
    /// # Errors
    ///
    /// As [`amplitude_spectrum`].
    pub fn order_spectrum(&self) -> Result<Spectrum, AnalysisError> {
        amplitude_spectrum(&self.samples, self.samples_per_rev as f64, Window::Hann)
    }

    /// The time-synchronous average: one revolution, each angle's samples
    /// averaged over the whole revolutions held. What is locked to the
    /// shaft stays; what is not falls as 1/√revolutions.
    pub fn synchronous_average(&self) -> Vec<f64> {
        let (n, revs) = (self.samples_per_rev, self.revolutions());
        let mut mean = vec![0.0; n];
        for rev in self.samples.chunks_exact(n) {
            for (m, v) in mean.iter_mut().zip(rev) {
                *m += v;
            }
        }
        mean.iter_mut().for_each(|m| *m /= revs.max(1) as f64);
        mean
    }

    /// The signal with its synchronous average taken out of every
    /// revolution: the residual in which a bearing's non-synchronous
    /// impacts remain (Randall & Antoni 2011, §2.2.1).
    pub fn without_synchronous_average(&self) -> Self {
        let mean = self.synchronous_average();
        let samples = self
            .samples
            .iter()
            .enumerate()
            .map(|(i, v)| v - mean[i % self.samples_per_rev])
            .collect();
        Self { samples, ..*self }
    }

    /// Read back at the instants `start_s + k/sample_rate_hz` (k < `len`)
    /// that fall inside the revolutions held, by four-point cubic
    /// interpolation over the angle `angle` it was taken on: the time of
    /// the first such instant and the samples from there.
    pub fn to_time(
        &self,
        angle: &ShaftAngle,
        sample_rate_hz: f64,
        start_s: f64,
        len: usize,
    ) -> (f64, Vec<f64>) {
        let n = self.samples_per_rev as f64;
        let last = self.samples.len().saturating_sub(3) as f64;
        let (first_pulse, last_pulse) = (angle.first_pulse_s(), angle.last_pulse_s());
        let mut first = None;
        let mut out = Vec::new();
        for k in 0..len {
            let t = start_s + k as f64 / sample_rate_hz;
            if t < first_pulse || t > last_pulse {
                continue;
            }
            let at = (angle.revolutions_at(t) - self.first_revolution as f64) * n;
            if (1.0..=last).contains(&at) {
                first.get_or_insert(t);
                out.push(catmull_rom(&self.samples, at));
            } else if first.is_some() {
                break;
            }
        }
        (first.unwrap_or(start_s), out)
    }
}

/// `signal`, sampled at `sample_rate_hz` from `start_s`, read at
/// `samples_per_rev` equal increments of the shaft angle `angle` over
/// every whole revolution both cover.
///
/// Choose `samples_per_rev` so that it times the lowest shaft rate is at
/// least the signal's own rate (the angular rate is then never lower than
/// the time rate and nothing aliases).
///
/// # Errors
///
/// [`OrderError::SamplesPerRev`], [`OrderError::Overlap`];
/// [`OrderError::Signal`] for a non-finite sample, rate or start.
pub fn angular_resample(
    signal: &[f64],
    sample_rate_hz: f64,
    start_s: f64,
    angle: &ShaftAngle,
    samples_per_rev: usize,
) -> Result<AngularSignal, OrderError> {
    if !(2..=MAX_SAMPLES_PER_REV).contains(&samples_per_rev) {
        return Err(OrderError::SamplesPerRev {
            value: samples_per_rev,
            max: MAX_SAMPLES_PER_REV,
        });
    }
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(AnalysisError::NonPositiveRate {
            rate: sample_rate_hz,
        }
        .into());
    }
    if let Some(index) = signal.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::NonFinite { index }.into());
    }
    // Catmull–Rom needs a sample either side: the usable span is from the
    // second sample to the last but one.
    let end_s = start_s + signal.len().saturating_sub(1) as f64 / sample_rate_hz;
    let (lo_s, hi_s) = (start_s + 1.0 / sample_rate_hz, end_s - 1.0 / sample_rate_hz);
    let first_rev = (0..=angle.revolutions()).find(|&k| angle.times[k] >= lo_s);
    let last_rev = (0..=angle.revolutions())
        .rev()
        .find(|&k| angle.times[k] <= hi_s);
    let overlap = |revolutions| OrderError::Overlap {
        start_s,
        end_s,
        first_pulse_s: angle.first_pulse_s(),
        last_pulse_s: angle.last_pulse_s(),
        revolutions,
        max_samples: MAX_ANGULAR_SAMPLES,
    };
    let (first, last) = match (first_rev, last_rev) {
        (Some(f), Some(l)) if start_s.is_finite() && l >= f + 2 => (f, l),
        _ => return Err(overlap(0)),
    };
    let revolutions = last - first;
    let count = revolutions * samples_per_rev;
    if count > MAX_ANGULAR_SAMPLES {
        return Err(overlap(revolutions));
    }
    let samples = (0..count)
        .map(|j| {
            let r = first as f64 + j as f64 / samples_per_rev as f64;
            catmull_rom(signal, (angle.time_at(r) - start_s) * sample_rate_hz)
        })
        .collect();
    Ok(AngularSignal {
        samples,
        samples_per_rev,
        first_revolution: first,
    })
}

/// `x` at fractional index `at` (1 ≤ at ≤ len − 2) by the four-point
/// Catmull–Rom cubic.
fn catmull_rom(x: &[f64], at: f64) -> f64 {
    let i = (at.floor() as usize).clamp(1, x.len() - 3);
    let u = at - i as f64;
    let (p0, p1, p2, p3) = (x[i - 1], x[i], x[i + 1], x[i + 2]);
    p1 + 0.5
        * u
        * (p2 - p0 + u * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + u * (3.0 * (p1 - p2) + p3 - p0)))
}

/// The order-tracked squared envelope spectrum of `band_hz`: the squared
/// envelope of a band fixed in hertz (where the structure rings, whatever
/// the speed) resampled at `samples_per_rev` a revolution of `angle`, and
/// its amplitude spectrum over orders. A defect whose impacts come a fixed
/// number of times a revolution shows as one line at that order even while
/// the speed runs up.
///
/// # Errors
///
/// As [`BandAnalyzer::squared_envelope_spectrum`] and [`angular_resample`].
pub fn order_tracked_envelope_spectrum(
    signal: &[f64],
    sample_rate_hz: f64,
    start_s: f64,
    angle: &ShaftAngle,
    band_hz: (f64, f64),
    samples_per_rev: usize,
) -> Result<Spectrum, OrderError> {
    let mut analyzer = BandAnalyzer::new(signal, sample_rate_hz)?;
    let (z, rate) = analyzer.complex_envelope(band_hz)?;
    let squared: Vec<f64> = z.iter().map(|c| c.norm_sqr()).collect();
    let tracked = angular_resample(&squared, rate, start_s, angle, samples_per_rev)?;
    Ok(tracked.order_spectrum()?)
}

/// The pulse times of a keyphasor channel: `samples` at `sample_rate_hz`,
/// the first at `start_s`, each pulse rising through `level` and falling
/// back through it; a pulse's time is the mean of its two crossings, each
/// interpolated linearly between the samples around it (exact for a pulse
/// with straight, symmetric flanks, such as the rig's triangle at half its
/// height, 0.5). A pulse cut by the start or the end of the record is left out.
pub fn pulse_times(samples: &[f64], sample_rate_hz: f64, start_s: f64, level: f64) -> Vec<f64> {
    let crossing = |k: usize| {
        let (a, b) = (samples[k - 1], samples[k]);
        start_s + (k as f64 - 1.0 + (level - a) / (b - a)) / sample_rate_hz
    };
    let mut times = Vec::new();
    let mut rising = None;
    for k in 1..samples.len() {
        let (before, now) = (samples[k - 1] >= level, samples[k] >= level);
        if !before && now {
            rising = Some(crossing(k));
        } else if before && !now {
            if let Some(r) = rising.take() {
                times.push(0.5 * (r + crossing(k)));
            }
        }
    }
    times
}

/// The instants a shaft turning by `angle_at` (rad, unwrapped, increasing)
/// passes each multiple of 2π, from samples of it every `dt_s` from
/// `start_s`, linearly between samples: what a keyphasor with a mark at
/// angle 0 gives. For a simulation's shaft angle, to test against.
pub fn pulses_from_angles(angles: &[f64], start_s: f64, dt_s: f64) -> Vec<f64> {
    let turn = std::f64::consts::TAU;
    let mut pulses = Vec::new();
    for (i, w) in angles.windows(2).enumerate() {
        let (a, b) = (w[0] / turn, w[1] / turn);
        let mark = a.floor() + 1.0;
        if b >= mark && b > a {
            pulses.push(start_s + (i as f64 + (mark - a) / (b - a)) * dt_s);
        }
    }
    pulses
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_symmetric_pulse_is_timed_at_its_peak_between_samples() {
        // Triangles of half-width 7.3 samples peaking at 20.4, 61.9 and
        // 103.15 samples (not on a sample), sampled at 1 kHz from 2 s; one
        // cut by the record's end is not a pulse.
        let peaks = [20.4, 61.9, 103.15, 139.0];
        let v: Vec<f64> = (0..140)
            .map(|k| {
                peaks
                    .iter()
                    .map(|p| (1.0 - (k as f64 - p).abs() / 7.3).max(0.0))
                    .fold(0.0, f64::max)
            })
            .collect();
        let t = pulse_times(&v, 1_000.0, 2.0, 0.5);
        assert_eq!(t.len(), 3, "{t:?}");
        for (got, p) in t.iter().zip(peaks) {
            assert!((got - (2.0 + p / 1_000.0)).abs() < 1e-12, "{got} vs {p}");
        }
    }

    /// A run-up at constant acceleration: revolutions(t) = f0·t + a·t²/2.
    fn runup(f0: f64, a: f64, t: f64) -> f64 {
        f0 * t + 0.5 * a * t * t
    }

    fn runup_pulses(f0: f64, a: f64, duration: f64) -> Vec<f64> {
        // Revolution k at the root of f0·t + a·t²/2 = k.
        (0..)
            .map(|k| ((f0 * f0 + 2.0 * a * k as f64).sqrt() - f0) / a)
            .take_while(|&t| t <= duration)
            .collect()
    }

    #[test]
    fn a_constant_acceleration_is_followed_exactly() {
        let (f0, a) = (95.0, 8.4);
        let pulses = runup_pulses(f0, a, 4.0);
        let angle = ShaftAngle::from_pulses(&pulses).unwrap();
        for r in [0.0, 0.37, 10.5, 200.25, (pulses.len() - 1) as f64 - 0.1] {
            let t = angle.time_at(r);
            assert!(
                (runup(f0, a, t) - r).abs() < 1e-9,
                "{r}: {}",
                runup(f0, a, t)
            );
        }
    }

    #[test]
    fn a_line_locked_to_the_shaft_sits_on_its_order_through_a_runup() {
        // 7.3 cycles a revolution while the shaft runs up from 95 to 130
        // rev/s in 4 s: over time the line spreads over 7.3·35 Hz = 1 000
        // bins of 0.25 Hz; over angle it is one line at order 7.3 (on a bin
        // for a whole number of revolutions ×10) of its amplitude.
        let (f0, a, fs) = (95.0, 8.75, 25_600.0);
        let x: Vec<f64> = (0..(4.0 * fs) as usize)
            .map(|i| (TAU * 7.3 * runup(f0, a, i as f64 / fs)).sin())
            .collect();
        let pulses = runup_pulses(f0, a, 4.0);
        let angle = ShaftAngle::from_pulses(&pulses).unwrap();
        let mut tracked = angular_resample(&x, fs, 0.0, &angle, 512).unwrap();
        let revs = tracked.revolutions() / 10 * 10;
        tracked.samples.truncate(revs * 512);
        let s = tracked.order_spectrum().unwrap();
        assert!((s.bin_hz - 1.0 / revs as f64).abs() < 1e-12);
        let peak = (1..s.amplitude.len())
            .max_by(|&i, &j| s.amplitude[i].total_cmp(&s.amplitude[j]))
            .unwrap();
        assert!(
            (s.freqs_hz[peak] - 7.3).abs() < 1e-9,
            "{}",
            s.freqs_hz[peak]
        );
        assert!(
            (s.amplitude[peak] - 1.0).abs() < 1e-3,
            "{}",
            s.amplitude[peak]
        );
    }

    #[test]
    fn the_difference_of_two_shafts_turns_at_the_difference_of_their_speeds() {
        // LP runs up from 95 rev/s at 8.75 rev/s², HP from 121.6 at 11.2:
        // their difference from 26.6 rev/s at 2.45 rev/s², a turn of it at
        // each root of 26.6·t + 1.225·t² = k.
        let (lp, hp) = (
            runup_pulses(95.0, 8.75, 4.0),
            runup_pulses(121.6, 11.2, 4.0),
        );
        let d = ShaftAngle::difference(
            &ShaftAngle::from_pulses(&hp).unwrap(),
            &ShaftAngle::from_pulses(&lp).unwrap(),
        )
        .unwrap();
        let exact = runup_pulses(26.6, 2.45, 4.0);
        assert!(
            d.revolutions() + 1 >= exact.len() - 1,
            "{}",
            d.revolutions()
        );
        for (k, t) in d.times.iter().enumerate() {
            assert!((t - exact[k]).abs() < 1e-9, "{k}: {t} {}", exact[k]);
        }
    }

    #[test]
    fn the_synchronous_average_keeps_what_the_shaft_drives() {
        // Order 3 plus a tone at a non-synchronous 2.5 orders: over an even
        // number of revolutions the average keeps order 3 alone, and the
        // residual holds the 2.5 orders alone.
        let n = 64;
        let samples: Vec<f64> = (0..40 * n)
            .map(|j| {
                let r = j as f64 / n as f64;
                (TAU * 3.0 * r).cos() + 0.5 * (TAU * 2.5 * r).sin()
            })
            .collect();
        let s = AngularSignal {
            samples,
            samples_per_rev: n,
            first_revolution: 0,
        };
        let mean = s.synchronous_average();
        for (j, m) in mean.iter().enumerate() {
            assert!((m - (TAU * 3.0 * j as f64 / n as f64).cos()).abs() < 1e-12);
        }
        let rest = s.without_synchronous_average();
        for (j, v) in rest.samples.iter().enumerate() {
            assert!((v - 0.5 * (TAU * 2.5 * j as f64 / n as f64).sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn pulses_are_where_the_angle_crosses_each_turn() {
        // A shaft at 100 rev/s sampled every 1/1024 s: pulse k at k/100 s.
        let dt = 1.0 / 1024.0;
        let angles: Vec<f64> = (0..1024)
            .map(|i| TAU * 100.0 * (i as f64 * dt + 1e-4))
            .collect();
        let p = pulses_from_angles(&angles, 0.0, dt);
        assert_eq!(p.len(), 99);
        for (k, t) in p.iter().enumerate() {
            assert!(
                (t - ((k + 1) as f64 / 100.0 - 1e-4)).abs() < 1e-12,
                "{k} {t}"
            );
        }
    }

    #[test]
    fn bad_pulses_and_densities_are_refused() {
        assert!(matches!(
            ShaftAngle::from_pulses(&[0.0, 0.01]),
            Err(OrderError::PulseCount { count: 2, .. })
        ));
        assert!(matches!(
            ShaftAngle::from_pulses(&[0.0, 0.01, 0.01]),
            Err(OrderError::PulsesNotIncreasing { index: 2, .. })
        ));
        assert!(matches!(
            ShaftAngle::from_pulses(&[0.0, f64::NAN, 0.02]),
            Err(OrderError::PulsesNotIncreasing { index: 1, .. })
        ));
        let angle = ShaftAngle::from_pulses(&[0.0, 0.01, 0.02, 0.03]).unwrap();
        let x = vec![0.0; 1000];
        assert!(matches!(
            angular_resample(&x, 10_000.0, 0.0, &angle, 1),
            Err(OrderError::SamplesPerRev { value: 1, .. })
        ));
        // The signal starts after the pulses end.
        assert!(matches!(
            angular_resample(&x, 10_000.0, 1.0, &angle, 64),
            Err(OrderError::Overlap { revolutions: 0, .. })
        ));
        let mut y = x.clone();
        y[3] = f64::INFINITY;
        assert!(matches!(
            angular_resample(&y, 10_000.0, 0.0, &angle, 64),
            Err(OrderError::Signal(AnalysisError::NonFinite { index: 3 }))
        ));
    }
}
