//! Frequency bands of one signal: the complex envelope of a band, its
//! squared envelope spectrum and its spectral kurtosis, from one FFT of the
//! signal (Randall & Antoni, MSSP 25 (2011) 485–520, §3).
//!
//! The complex envelope of the band [f1, f2] is the analytic signal's part
//! in that band shifted down by f1: its bins are 2·X_k for f1 ≤ k·Δf ≤ f2,
//! put at 0, 1, … of an inverse FFT of length M ≥ 2·(bins in the band), so
//! that |z|², whose spectrum is twice as wide as the band, does not wrap
//! round. The envelope then has M samples over the record (rate M·Δf), and
//! |z| is the analytic signal's magnitude at those instants.

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use rustfft::FftPlanner;

use super::spectrum::{
    amplitude_spectrum, check_finite, check_length, check_rate, AnalysisError, Spectrum, Window,
};

/// The half spectrum of one mean-removed signal, to cut bands out of.
pub struct BandAnalyzer {
    /// Bins 0 … N/2 of the FFT of the mean-removed signal.
    bins: Vec<Complex<f64>>,
    /// N, the signal's length.
    len: usize,
    /// Δf = rate/N, Hz.
    bin_hz: f64,
    planner: FftPlanner<f64>,
}

impl std::fmt::Debug for BandAnalyzer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BandAnalyzer")
            .field("len", &self.len)
            .field("bin_hz", &self.bin_hz)
            .finish_non_exhaustive()
    }
}

impl BandAnalyzer {
    /// The FFT of `signal` (mean removed) sampled at `sample_rate_hz`.
    ///
    /// # Errors
    ///
    /// [`AnalysisError::TooShort`], [`AnalysisError::NonPositiveRate`],
    /// [`AnalysisError::NonFinite`] as [`amplitude_spectrum`].
    pub fn new(signal: &[f64], sample_rate_hz: f64) -> Result<Self, AnalysisError> {
        let len = signal.len();
        check_length(len)?;
        check_rate(sample_rate_hz)?;
        check_finite(signal)?;
        let mean = signal.iter().sum::<f64>() / len as f64;
        let mut work: Vec<f64> = signal.iter().map(|v| v - mean).collect();
        let forward = RealFftPlanner::<f64>::new().plan_fft_forward(len);
        let mut bins = forward.make_output_vec();
        forward
            .process(&mut work, &mut bins)
            .map_err(|e| AnalysisError::Fft {
                message: e.to_string(),
            })?;
        Ok(Self {
            bins,
            len,
            bin_hz: sample_rate_hz / len as f64,
            planner: FftPlanner::new(),
        })
    }

    /// The bin spacing Δf, Hz.
    pub fn bin_hz(&self) -> f64 {
        self.bin_hz
    }

    /// The highest frequency of the signal, rate/2, Hz.
    pub fn nyquist_hz(&self) -> f64 {
        0.5 * self.len as f64 * self.bin_hz
    }

    /// The first and one past the last bin of `band_hz`, DC left out.
    fn band_bins(&self, band_hz: (f64, f64)) -> Result<(usize, usize), AnalysisError> {
        let (low_hz, high_hz) = band_hz;
        let error = AnalysisError::InvalidBand { low_hz, high_hz };
        if !(low_hz.is_finite() && low_hz >= 0.0 && high_hz > low_hz) {
            return Err(error);
        }
        let first = ((low_hz / self.bin_hz).ceil() as usize).max(1);
        let end = ((high_hz / self.bin_hz).floor() as usize + 1).min(self.bins.len());
        if first >= end {
            return Err(error);
        }
        Ok((first, end))
    }

    /// The complex envelope of `band_hz` and its sample rate, Hz (see the
    /// module's introduction). A sine of amplitude a in the band has |z| = a.
    ///
    /// # Errors
    ///
    /// [`AnalysisError::InvalidBand`] unless `0 <= low < high` and a bin
    /// other than DC lies in the band.
    pub fn complex_envelope(
        &mut self,
        band_hz: (f64, f64),
    ) -> Result<(Vec<Complex<f64>>, f64), AnalysisError> {
        let (first, end) = self.band_bins(band_hz)?;
        let count = end - first;
        let m = 2 * count;
        let nyquist = self.len.is_multiple_of(2).then_some(self.len / 2);
        // 2·X_k on the positive side (the Nyquist bin is its own mirror),
        // and the inverse FFT's missing 1/N.
        let norm = 1.0 / self.len as f64;
        let mut z: Vec<Complex<f64>> = vec![Complex::new(0.0, 0.0); m];
        for (slot, k) in z.iter_mut().zip(first..end) {
            let factor = if Some(k) == nyquist { 1.0 } else { 2.0 };
            *slot = self.bins[k] * (factor * norm);
        }
        self.planner.plan_fft_inverse(m).process(&mut z);
        Ok((z, m as f64 * self.bin_hz))
    }

    /// The amplitude spectrum ([`Window::Hann`]) of the squared envelope
    /// |z|² of `band_hz`, mean removed: a carrier A·(1 + μ·cos 2πfm·t) in
    /// the band reads 2·μ·A² at fm (and μ²·A²/2 at 2·fm). Bins are Δf apart,
    /// up to the band's width.
    ///
    /// # Errors
    ///
    /// As [`Self::complex_envelope`]; [`AnalysisError::TooShort`] for a band
    /// of fewer than two bins.
    pub fn squared_envelope_spectrum(
        &mut self,
        band_hz: (f64, f64),
    ) -> Result<Spectrum, AnalysisError> {
        let (z, rate) = self.complex_envelope(band_hz)?;
        let squared: Vec<f64> = z.iter().map(Complex::norm_sqr).collect();
        amplitude_spectrum(&squared, rate, Window::Hann)
    }

    /// The spectral kurtosis of `band_hz`: ⟨|z|⁴⟩/⟨|z|²⟩² − 2 of its
    /// complex envelope. 0 for Gaussian noise, −1 for a steady sine, large
    /// for a band that rings with sparse impulses. `None` for a band with
    /// no energy.
    ///
    /// # Errors
    ///
    /// As [`Self::complex_envelope`].
    pub fn kurtosis(&mut self, band_hz: (f64, f64)) -> Result<Option<f64>, AnalysisError> {
        let (z, _) = self.complex_envelope(band_hz)?;
        let n = z.len() as f64;
        let (mut second, mut fourth) = (0.0, 0.0);
        for c in &z {
            let p = c.norm_sqr();
            second += p;
            fourth += p * p;
        }
        let (second, fourth) = (second / n, fourth / n);
        Ok((second > 0.0).then(|| fourth / (second * second) - 2.0))
    }
}

/// The squared envelope spectrum of `signal` in `band_hz`
/// ([`BandAnalyzer::squared_envelope_spectrum`]): the plain first step of
/// bearing diagnostics.
///
/// # Errors
///
/// As [`BandAnalyzer::new`] and [`BandAnalyzer::squared_envelope_spectrum`].
pub fn squared_envelope_spectrum(
    signal: &[f64],
    sample_rate_hz: f64,
    band_hz: (f64, f64),
) -> Result<Spectrum, AnalysisError> {
    BandAnalyzer::new(signal, sample_rate_hz)?.squared_envelope_spectrum(band_hz)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    const FS: f64 = 8192.0;
    const N: usize = 8192;

    fn am_carrier(a: f64, mu: f64, fc: f64, fm: f64) -> Vec<f64> {
        (0..N)
            .map(|n| {
                let t = n as f64 / FS;
                a * (1.0 + mu * (TAU * fm * t).cos()) * (TAU * fc * t).cos()
            })
            .collect()
    }

    #[test]
    fn a_sine_has_its_amplitude_as_envelope_and_kurtosis_minus_one() {
        let x = am_carrier(0.7, 0.0, 1000.0, 0.0);
        let mut b = BandAnalyzer::new(&x, FS).unwrap();
        let (z, rate) = b.complex_envelope((900.0, 1100.0)).unwrap();
        assert_eq!(rate, 2.0 * 201.0);
        for c in &z {
            assert!((c.norm() - 0.7).abs() < 1e-12, "{}", c.norm());
        }
        let k = b.kurtosis((900.0, 1100.0)).unwrap().unwrap();
        assert!((k + 1.0).abs() < 1e-9, "{k}");
        // Nothing in a band without it.
        let (away, _) = b.complex_envelope((2000.0, 2100.0)).unwrap();
        assert!(away.iter().all(|c| c.norm() < 1e-9));
    }

    #[test]
    fn squared_envelope_of_an_am_carrier_reads_two_mu_a_squared() {
        // |z|² = A²(1 + μ cos)² = A²(1 + μ²/2) + 2μA² cos Ω t + μ²A²/2 cos 2Ω t.
        let (a, mu, fm) = (0.5, 0.3, 37.0);
        let x = am_carrier(a, mu, 2000.0, fm);
        let s = squared_envelope_spectrum(&x, FS, (1800.0, 2200.0)).unwrap();
        assert!(
            (s.amplitude_at(fm) - 2.0 * mu * a * a).abs() < 1e-9,
            "{}",
            s.amplitude_at(fm)
        );
        let second = s.amplitude_at(2.0 * fm);
        assert!((second - 0.5 * mu * mu * a * a).abs() < 1e-9, "{second}");
        assert!((s.bin_hz - FS / N as f64).abs() < 1e-12);
    }

    #[test]
    fn gaussian_noise_has_zero_kurtosis_and_impulses_a_large_one() {
        use rand_distr_free::normal;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let noise: Vec<f64> = (0..N).map(|_| normal(&mut rng)).collect();
        let mut b = BandAnalyzer::new(&noise, FS).unwrap();
        let k = b.kurtosis((1000.0, 3000.0)).unwrap().unwrap();
        // Sampling error of the estimate: about √(20/samples) ≈ 0.05.
        assert!(k.abs() < 0.15, "{k}");
        // A decaying 2 kHz ring every 0.1 s: sparse, so very kurtic.
        let ringing: Vec<f64> = (0..N)
            .map(|n| {
                let t = (n as f64 / FS) % 0.1;
                (-t / 2e-3).exp() * (TAU * 2000.0 * t).sin()
            })
            .collect();
        let mut b = BandAnalyzer::new(&ringing, FS).unwrap();
        let k = b.kurtosis((1500.0, 2500.0)).unwrap().unwrap();
        assert!(k > 5.0, "{k}");
    }

    #[test]
    fn bad_bands_are_refused() {
        let x = am_carrier(1.0, 0.0, 1000.0, 0.0);
        let mut b = BandAnalyzer::new(&x, FS).unwrap();
        for band in [(-1.0, 10.0), (10.0, 10.0), (f64::NAN, 10.0), (0.0, 0.5)] {
            assert!(matches!(
                b.complex_envelope(band),
                Err(AnalysisError::InvalidBand { .. })
            ));
        }
    }

    /// Standard normal numbers without a distribution crate (Box–Muller).
    mod rand_distr_free {
        use rand::Rng;
        pub fn normal(rng: &mut impl Rng) -> f64 {
            let (u, v): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        }
    }
}
