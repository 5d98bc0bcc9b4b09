//! Cepstral pre-whitening (Sawalhi & Randall; Borghesani, Pennacchi,
//! Randall, Sawalhi & Antoni, MSSP 36 (2013) 370–384): the signal with its
//! real cepstrum set to zero but for the zero quefrency, which is the
//! inverse FFT of X/|X|. Every discrete line (shaft harmonics, tones,
//! hum) and every transfer path's colouring is flattened to one common
//! level, while the phases, and with them the timing of impulses, stay: a
//! train of impacts stands out of the deterministic part without knowing
//! the speed.

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

use super::spectrum::{check_finite, check_length, AnalysisError};

/// Bins whose magnitude is below this fraction of the largest are set to
/// zero instead of being raised to unit magnitude (they hold no phase
/// worth keeping, only rounding).
const SILENT_BIN: f64 = 1e-12;

/// The cepstrally pre-whitened `signal`: the mean removed, every bin of
/// its FFT scaled to unit magnitude (DC to zero), transformed back. The
/// result is normalised to unit RMS.
///
/// # Errors
///
/// [`AnalysisError::TooShort`] for fewer than [`MIN_SIGNAL_LEN`](crate::spectrum::MIN_SIGNAL_LEN) samples,
/// [`AnalysisError::NonFinite`] for a NaN or infinite sample.
pub fn cepstral_prewhitening(signal: &[f64]) -> Result<Vec<f64>, AnalysisError> {
    let len = signal.len();
    check_length(len)?;
    check_finite(signal)?;
    let fft_error = |e: realfft::FftError| AnalysisError::Fft {
        message: e.to_string(),
    };
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(len);
    let inverse = planner.plan_fft_inverse(len);
    let mean = signal.iter().sum::<f64>() / len as f64;
    let mut work: Vec<f64> = signal.iter().map(|v| v - mean).collect();
    let mut bins = forward.make_output_vec();
    forward.process(&mut work, &mut bins).map_err(fft_error)?;
    let largest = bins.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let nyquist = len.is_multiple_of(2).then_some(len / 2);
    for (k, c) in bins.iter_mut().enumerate() {
        let magnitude = c.norm();
        *c = if k == 0 || magnitude <= SILENT_BIN * largest {
            Complex::new(0.0, 0.0)
        } else if Some(k) == nyquist {
            // The inverse real FFT needs a real Nyquist bin.
            Complex::new(c.re.signum(), 0.0)
        } else {
            *c / magnitude
        };
    }
    let mut out = inverse.make_output_vec();
    inverse.process(&mut bins, &mut out).map_err(fft_error)?;
    let rms = (out.iter().map(|v| v * v).sum::<f64>() / len as f64).sqrt();
    if rms > 0.0 {
        for v in &mut out {
            *v /= rms;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::{amplitude_spectrum, Window};
    use std::f64::consts::TAU;

    #[test]
    fn a_unit_impulse_keeps_its_place_and_the_spectrum_goes_flat() {
        // δ[n − n0] has |X| = 1 at every bin already: whitening keeps it
        // an impulse at n0 (less its mean, which the DC bin carried).
        let n = 1024;
        let mut x = vec![0.0; n];
        x[100] = 5.0;
        let y = cepstral_prewhitening(&x).unwrap();
        let peak = (0..n).max_by(|&a, &b| y[a].total_cmp(&y[b])).unwrap();
        assert_eq!(peak, 100);
        // A tone, two bin-centred sines far apart in level and a decay:
        // every bin comes out at the same amplitude.
        let tones: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 / n as f64;
                100.0 * (TAU * 50.0 * t).sin() + 0.01 * (TAU * 200.0 * t).cos()
            })
            .collect();
        let w = cepstral_prewhitening(&tones).unwrap();
        let s = amplitude_spectrum(&w, n as f64, Window::Rectangular).unwrap();
        let (a50, a200) = (s.amplitude_at(50.0), s.amplitude_at(200.0));
        assert!((a50 / a200 - 1.0).abs() < 1e-9, "{a50} {a200}");
        // Unit RMS: two equal sines of amplitude 1 (RMS 1).
        assert!((a50 - 1.0).abs() < 1e-9, "{a50}");
    }

    #[test]
    fn whitening_does_not_depend_on_the_scale() {
        let x: Vec<f64> = (0..500).map(|k| ((k * k) % 17) as f64 - 3.0).collect();
        let scaled: Vec<f64> = x.iter().map(|v| 1e4 * v).collect();
        let (a, b) = (
            cepstral_prewhitening(&x).unwrap(),
            cepstral_prewhitening(&scaled).unwrap(),
        );
        for (p, q) in a.iter().zip(&b) {
            assert!((p - q).abs() < 1e-9);
        }
        assert!(matches!(
            cepstral_prewhitening(&[1.0, f64::NAN, 0.0, 1.0]),
            Err(AnalysisError::NonFinite { index: 1 })
        ));
    }
}
