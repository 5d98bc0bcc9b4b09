//! The full diagnosis procedure at a varying speed (Randall & Antoni,
//! MSSP 25 (2011) 485–520, §2.2 and §5): what is locked to each shaft is
//! removed in that shaft's angle domain (its time-synchronous average,
//! taken out of every revolution, [`crate::order::AngularSignal::without_synchronous_average`]),
//! the rest is read back at the original instants (the casing's modes are
//! fixed in hertz, not in orders), cepstrally pre-whitened, the kurtogram
//! chooses the band, and that band's squared envelope is order-tracked
//! over the angle the defect is locked to. A line's place in the result is
//! read by [`line_centre`], between bins.

use super::kurtogram::BandKurtosis;
use super::order::{angular_resample, order_tracked_envelope_spectrum, OrderError, ShaftAngle};
use super::procedure::whitened_band;
use super::spectrum::Spectrum;

/// What [`order_tracked_full_procedure`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedProcedure {
    /// The band the kurtogram chose, Hz.
    pub band: BandKurtosis,
    /// The order-tracked squared envelope spectrum of that band, over
    /// orders of the reference angle.
    pub spectrum: Spectrum,
}

/// The full procedure on `signal` (at `sample_rate_hz` from `start_s`):
/// the synchronous average of each of `shafts` removed in its angle
/// domain (`removal_samples_per_rev` a turn), pre-whitening (less
/// [`EDGE_TRIM`](crate::procedure::EDGE_TRIM) at either end), the
/// kurtogram's band over 0 … `top_hz` down to `min_bandwidth_hz`, and that
/// band's squared envelope tracked over `reference` at
/// `tracking_samples_per_rev`.
///
/// # Errors
///
/// As [`angular_resample`], [`whitened_band`] and
/// [`order_tracked_envelope_spectrum`].
#[allow(clippy::too_many_arguments)]
pub fn order_tracked_full_procedure(
    signal: &[f64],
    sample_rate_hz: f64,
    start_s: f64,
    shafts: &[&ShaftAngle],
    reference: &ShaftAngle,
    removal_samples_per_rev: usize,
    tracking_samples_per_rev: usize,
    (min_bandwidth_hz, top_hz): (f64, f64),
) -> Result<TrackedProcedure, OrderError> {
    let (mut x, mut start) = (signal.to_vec(), start_s);
    for shaft in shafts {
        let residual = angular_resample(&x, sample_rate_hz, start, shaft, removal_samples_per_rev)?
            .without_synchronous_average();
        (start, x) = residual.to_time(shaft, sample_rate_hz, start, x.len());
    }
    let (white, trim, _, band) = whitened_band(&x, sample_rate_hz, min_bandwidth_hz, top_hz)?;
    let start = start + trim as f64 / sample_rate_hz;
    let spectrum = order_tracked_envelope_spectrum(
        &white,
        sample_rate_hz,
        start,
        reference,
        (band.low_hz, band.high_hz),
        tracking_samples_per_rev,
    )?;
    Ok(TrackedProcedure { band, spectrum })
}

/// Where the line near `near` (within `half_width`, in the spectrum's
/// units) lies between bins, and its height: the largest bin there and
/// the offset δ of the Hann window's main lobe through it and its larger
/// neighbour (Grandke, IEEE Trans. Instrum. Meas. 32 (1983) 350–355: with
/// α the neighbour's amplitude over the peak's, δ = (2α − 1)/(α + 1)
/// bins toward the neighbour; exact for one sine, the centre of a line a
/// random modulation broadens). `None` with no bin there.
pub fn line_centre(s: &Spectrum, near: f64, half_width: f64) -> Option<(f64, f64)> {
    let peak = (1..s.amplitude.len().saturating_sub(1))
        .filter(|&i| (s.freqs_hz[i] - near).abs() <= half_width)
        .max_by(|&i, &j| s.amplitude[i].total_cmp(&s.amplitude[j]))?;
    let (left, right) = (s.amplitude[peak - 1], s.amplitude[peak + 1]);
    let (side, toward) = if right >= left {
        (right, 1.0)
    } else {
        (left, -1.0)
    };
    let a = s.amplitude[peak];
    let alpha = if a > 0.0 { side / a } else { 0.0 };
    let delta = ((2.0 * alpha - 1.0) / (alpha + 1.0)).clamp(0.0, 1.0);
    Some((s.freqs_hz[peak] + toward * delta * s.bin_hz, a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::order::AngularSignal;
    use crate::spectrum::{amplitude_spectrum, Window};
    use std::f64::consts::TAU;

    #[test]
    fn a_sine_between_bins_is_placed_exactly() {
        // Hann, 1024 samples at 1024 Hz: sines at 100.0, 100.3, 100.5 and
        // 99.8 Hz are found there to 1e-4 bins (Grandke's form is exact
        // for the positive-frequency lobe; the image at −f leaks ~1e-7).
        for f in [100.0, 100.3, 100.5, 99.8] {
            let x: Vec<f64> = (0..1024)
                .map(|i| (TAU * f * i as f64 / 1024.0 + 0.4).sin())
                .collect();
            let s = amplitude_spectrum(&x, 1024.0, Window::Hann).unwrap();
            let (at, _) = line_centre(&s, 100.0, 3.0).unwrap();
            assert!((at - f).abs() < 1e-4, "{f}: {at}");
        }
    }

    #[test]
    fn back_in_time_an_angular_signal_is_the_signal_again() {
        // A shaft running up from 95 rev/s: 3 kHz in time, resampled at 1024
        // a turn (≥ 97 kHz) and read back at 25.6 kHz, returns within 0.7 %
        // of its amplitude. Catmull–Rom at a half-sample offset has the
        // gain (9·cos(ω/2) − cos(3ω/2))/8: 0.9935 at 8.5 samples a period
        // (the first pass), 1 − 3e-6 at 32 (the second).
        let (f0, a, fs) = (95.0, 8.75, 25_600.0);
        let pulses: Vec<f64> = (0..)
            .map(|k| ((f0 * f0 + 2.0 * a * k as f64).sqrt() - f0) / a)
            .take_while(|&t| t <= 1.0)
            .collect();
        let angle = ShaftAngle::from_pulses(&pulses).unwrap();
        let x: Vec<f64> = (0..fs as usize)
            .map(|i| (TAU * 3_000.0 * i as f64 / fs).sin())
            .collect();
        let tracked: AngularSignal = angular_resample(&x, fs, 0.0, &angle, 1024).unwrap();
        let (start, back) = tracked.to_time(&angle, fs, 0.0, x.len());
        let first = (start * fs).round() as usize;
        assert!((start * fs - first as f64).abs() < 1e-6);
        assert!(back.len() > 24_000, "{}", back.len());
        for (k, v) in back.iter().enumerate() {
            assert!((v - x[first + k]).abs() < 7e-3, "{k}: {v} {}", x[first + k]);
        }
    }
}
