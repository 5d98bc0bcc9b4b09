//! Envelope (demodulation) spectrum, the standard tool for finding
//! rolling-bearing defect frequencies.
//!
//! A localised defect excites a structural resonance once per impact; the
//! defect frequency shows up as a modulation of that resonance rather than
//! as a line of its own. [`envelope_spectrum`] band-passes the signal around
//! the resonance, takes the magnitude of the analytic signal (the envelope)
//! and returns the amplitude spectrum of the envelope, in which the
//! modulation frequencies appear as lines.

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

use super::spectrum::{
    amplitude_spectrum, check_finite, check_length, check_rate, AnalysisError, Spectrum, Window,
};

/// Envelope spectrum of `signal` sampled at `sample_rate_hz`, demodulating
/// the band `band_hz = (low_hz, high_hz)`.
///
/// Steps: the mean is removed; the signal is band-passed in the frequency
/// domain (bins with `low_hz <= f <= high_hz` are kept, all others, and DC,
/// are zeroed); the analytic signal `z = x_bp + i H[x_bp]` is formed with
/// the Hilbert transform `H` (done as `-i X` on the positive-frequency bins,
/// inverted with a real inverse FFT, which equals the imaginary part of the
/// usual complex analytic-signal construction); its magnitude is the
/// envelope; the result is the [`Window::Hann`] amplitude spectrum of the
/// mean-removed envelope (see [`amplitude_spectrum`]).
///
/// For a carrier `A (1 + m cos(2 pi f_m t)) cos(2 pi f_c t)` whose sidebands
/// lie inside the band, the result has a line of amplitude `m A` at `f_m`.
/// `high_hz` may exceed the Nyquist frequency (the band then runs up to it).
/// The transform is circular, so the band-pass is sharpest and the envelope
/// cleanest when the record holds whole periods of the carrier; the Hann
/// window suppresses most of the edge effects otherwise.
///
/// # Errors
///
/// [`AnalysisError::TooShort`] for fewer than [`MIN_SIGNAL_LEN`](crate::spectrum::MIN_SIGNAL_LEN) samples,
/// [`AnalysisError::NonPositiveRate`] for a sample rate that is not a finite
/// positive number, [`AnalysisError::InvalidBand`] unless
/// `0 <= low_hz < high_hz` with `low_hz` finite, or when no bin other than
/// DC falls inside the band, [`AnalysisError::NonFinite`] for a NaN or
/// infinite sample.
pub fn envelope_spectrum(
    signal: &[f64],
    sample_rate_hz: f64,
    band_hz: (f64, f64),
) -> Result<Spectrum, AnalysisError> {
    let len = signal.len();
    check_length(len)?;
    check_rate(sample_rate_hz)?;
    let (low_hz, high_hz) = band_hz;
    let band_error = AnalysisError::InvalidBand { low_hz, high_hz };
    // Written so that NaN edges fail the test.
    if !(low_hz.is_finite() && low_hz >= 0.0 && high_hz > low_hz) {
        return Err(band_error);
    }
    check_finite(signal)?;

    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(len);
    let inverse = planner.plan_fft_inverse(len);
    let fft_error = |e: realfft::FftError| AnalysisError::Fft {
        message: e.to_string(),
    };

    let mean = signal.iter().sum::<f64>() / len as f64;
    let mut work: Vec<f64> = signal.iter().map(|v| v - mean).collect();
    let mut in_phase = forward.make_output_vec();
    let scratch_len = forward.get_scratch_len().max(inverse.get_scratch_len());
    let mut scratch = vec![Complex::new(0.0, 0.0); scratch_len];
    forward
        .process_with_scratch(&mut work, &mut in_phase, &mut scratch)
        .map_err(fft_error)?;

    // Band-pass. DC always goes (the mean is removed); for even lengths the
    // Nyquist bin is kept real, as the inverse real FFT requires.
    let bin_hz = sample_rate_hz / len as f64;
    let nyquist = if len.is_multiple_of(2) {
        Some(len / 2)
    } else {
        None
    };
    let mut kept = 0usize;
    for (k, c) in in_phase.iter_mut().enumerate() {
        let f = k as f64 * bin_hz;
        if k == 0 || f < low_hz || f > high_hz {
            *c = Complex::new(0.0, 0.0);
        } else {
            kept += 1;
            if Some(k) == nyquist {
                c.im = 0.0;
            }
        }
    }
    if kept == 0 {
        return Err(band_error);
    }

    // Hilbert transform: multiply positive frequencies by -i; its DC and
    // Nyquist components are zero.
    let mut quadrature: Vec<Complex<f64>> = in_phase
        .iter()
        .enumerate()
        .map(|(k, c)| {
            if k == 0 || Some(k) == nyquist {
                Complex::new(0.0, 0.0)
            } else {
                Complex::new(c.im, -c.re)
            }
        })
        .collect();

    let mut x_bp = inverse.make_output_vec();
    let mut h_bp = inverse.make_output_vec();
    inverse
        .process_with_scratch(&mut in_phase, &mut x_bp, &mut scratch)
        .map_err(fft_error)?;
    inverse
        .process_with_scratch(&mut quadrature, &mut h_bp, &mut scratch)
        .map_err(fft_error)?;

    // The inverse FFT is unnormalised.
    let norm = 1.0 / len as f64;
    let envelope: Vec<f64> = x_bp
        .iter()
        .zip(&h_bp)
        .map(|(re, im)| re.hypot(*im) * norm)
        .collect();

    amplitude_spectrum(&envelope, sample_rate_hz, Window::Hann)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::PI;

    const FS: f64 = 25_600.0;
    const LEN: usize = 25_600; // one second: 1 Hz bins
    const CARRIER: f64 = 3_000.0;
    const MOD: f64 = 97.0;
    const BAND: (f64, f64) = (2_000.0, 4_000.0);

    /// `amp (1 + depth cos(2 pi f_m t)) cos(2 pi f_c t)`.
    fn am(len: usize, fs: f64, carrier: f64, amp: f64, depth: f64) -> Vec<f64> {
        (0..len)
            .map(|n| {
                let t = n as f64 / fs;
                amp * (1.0 + depth * (2.0 * PI * MOD * t).cos()) * (2.0 * PI * carrier * t).cos()
            })
            .collect()
    }

    /// Frequency of the largest bin.
    fn strongest(s: &Spectrum) -> f64 {
        let k = (0..s.amplitude.len())
            .max_by(|&i, &j| s.amplitude[i].total_cmp(&s.amplitude[j]))
            .unwrap();
        s.freqs_hz[k]
    }

    #[test]
    fn am_carrier_gives_line_at_modulation_frequency_with_amplitude_m_a() {
        for &(amp, depth) in &[(2.0, 0.5), (0.3, 0.1), (1.0, 0.9)] {
            let s = envelope_spectrum(&am(LEN, FS, CARRIER, amp, depth), FS, BAND).unwrap();
            assert_eq!(strongest(&s), MOD);
            let line = s.amplitude_at(MOD);
            assert!(
                (line / (depth * amp) - 1.0).abs() < 0.02,
                "A = {amp}, m = {depth}: line {line}"
            );
            // The envelope is a pure cosine: no harmonic of it.
            assert!(s.amplitude_at(2.0 * MOD) < 1e-3 * depth * amp);
        }
    }

    #[test]
    fn pure_carrier_has_no_line_at_modulation_frequency() {
        let amp = 2.0;
        let s = envelope_spectrum(&am(LEN, FS, CARRIER, amp, 0.0), FS, BAND).unwrap();
        assert!(s.amplitude_at(MOD) < 0.01 * amp);
        assert!(s.amplitude.iter().all(|&a| a < 1e-9));
    }

    #[test]
    fn out_of_band_content_is_rejected() {
        // A strong 97 Hz line and a 500 Hz line in the raw signal (e.g.
        // unbalance) must not leak into the demodulated result.
        let (amp, depth) = (1.0, 0.4);
        let x: Vec<f64> = am(LEN, FS, CARRIER, amp, depth)
            .iter()
            .enumerate()
            .map(|(n, v)| {
                let t = n as f64 / FS;
                v + 5.0 * (2.0 * PI * MOD * t).sin() + 3.0 * (2.0 * PI * 500.0 * t).cos() + 7.0
            })
            .collect();
        let s = envelope_spectrum(&x, FS, BAND).unwrap();
        assert_eq!(strongest(&s), MOD);
        assert!((s.amplitude_at(MOD) / (depth * amp) - 1.0).abs() < 0.02);
        assert!(s.amplitude_at(500.0) < 1e-3);
    }

    #[test]
    fn off_bin_carrier_and_noise() {
        let (amp, depth) = (1.0, 0.3);
        let mut rng = StdRng::seed_from_u64(42);
        let x: Vec<f64> = am(LEN, FS, CARRIER + 0.37, amp, depth)
            .iter()
            .map(|v| v + rng.gen_range(-0.1..0.1))
            .collect();
        let s = envelope_spectrum(&x, FS, BAND).unwrap();
        assert_eq!(strongest(&s), MOD);
        assert!(
            (s.amplitude_at(MOD) / (depth * amp) - 1.0).abs() < 0.02,
            "{}",
            s.amplitude_at(MOD)
        );
    }

    #[test]
    fn odd_length_and_band_above_nyquist() {
        // Odd length with 1 Hz bins; the band runs to (past) Nyquist.
        let (len, fs) = (25_601, 25_601.0);
        let (amp, depth) = (1.5, 0.2);
        let x = am(len, fs, 6_000.0, amp, depth);
        let s = envelope_spectrum(&x, fs, (5_000.0, 1.0e6)).unwrap();
        assert_eq!(s.amplitude.len(), len / 2 + 1);
        let line = s.amplitude_at(MOD);
        assert!((line / (depth * amp) - 1.0).abs() < 0.02, "{line}");
    }

    #[test]
    fn error_cases() {
        let x = am(1024, FS, CARRIER, 1.0, 0.5);
        assert_eq!(
            envelope_spectrum(&x[..3], FS, BAND).unwrap_err(),
            AnalysisError::TooShort { len: 3, min: 4 }
        );
        assert_eq!(
            envelope_spectrum(&x, -FS, BAND).unwrap_err(),
            AnalysisError::NonPositiveRate { rate: -FS }
        );
        for band in [
            (4_000.0, 2_000.0),
            (3_000.0, 3_000.0),
            (-1.0, 2_000.0),
            (f64::INFINITY, f64::INFINITY),
            (20_000.0, 30_000.0), // above Nyquist: no bins
            (3_000.1, 3_000.2),   // between bins (25 Hz apart)
        ] {
            assert_eq!(
                envelope_spectrum(&x, FS, band).unwrap_err(),
                AnalysisError::InvalidBand {
                    low_hz: band.0,
                    high_hz: band.1
                },
                "{band:?}"
            );
        }
        assert!(matches!(
            envelope_spectrum(&x, FS, (f64::NAN, 1.0)),
            Err(AnalysisError::InvalidBand { .. })
        ));
        let mut bad = x.clone();
        bad[10] = f64::NAN;
        assert_eq!(
            envelope_spectrum(&bad, FS, BAND).unwrap_err(),
            AnalysisError::NonFinite { index: 10 }
        );
    }
}
