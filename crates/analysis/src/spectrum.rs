//! Amplitude-calibrated single-sided spectra.
//!
//! [`amplitude_spectrum`] turns a real signal into a single-sided amplitude
//! spectrum: the mean is removed, a window is applied, and the magnitudes are
//! scaled by the window's coherent gain so that a sine of amplitude `a` reads
//! `a` (not `a / 2`, not `a * N / 2`). [`SpectrumAnalyzer`] does the same for
//! a fixed signal length while reusing the FFT plan and all buffers, so that
//! repeated calls do not allocate.
//!
//! All windows are *periodic* (DFT-even) windows, the usual choice for
//! spectral analysis: for a sine exactly on a bin centre the Hann and
//! rectangular readings are then exact.

use std::fmt;
use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use thiserror::Error;

/// Shortest signal accepted by the spectral routines of this module
/// ([`amplitude_spectrum`], [`SpectrumAnalyzer`] and the envelope spectrum).
pub const MIN_SIGNAL_LEN: usize = 4;

/// Errors reported by the signal-analysis routines.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    /// The signal has fewer samples than the routine needs.
    #[error("signal too short: {len} samples, need at least {min}")]
    TooShort {
        /// Number of samples given.
        len: usize,
        /// Minimum number of samples required.
        min: usize,
    },
    /// The sample rate is zero, negative, NaN or infinite.
    #[error("sample rate must be a finite positive number of Hz, got {rate}")]
    NonPositiveRate {
        /// The rejected sample rate in Hz.
        rate: f64,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite")]
    NonFinite {
        /// Index of the first non-finite sample.
        index: usize,
    },
    /// Two lengths that must agree do not (e.g. the `x` and `y` coordinates
    /// of an orbit, or a signal and the length a [`SpectrumAnalyzer`] was
    /// built for).
    #[error("length mismatch: expected {expected} samples, got {actual}")]
    LengthMismatch {
        /// The required length.
        expected: usize,
        /// The length given.
        actual: usize,
    },
    /// A frequency band is not a usable `low < high` range of non-negative
    /// frequencies, or it contains no frequency bin.
    #[error("invalid frequency band [{low_hz}, {high_hz}] Hz")]
    InvalidBand {
        /// Lower edge of the rejected band in Hz.
        low_hz: f64,
        /// Upper edge of the rejected band in Hz.
        high_hz: f64,
    },
    /// The FFT library reported an error (not expected in practice: buffer
    /// sizes are set up by this module).
    #[error("FFT failed: {message}")]
    Fft {
        /// The FFT library's description of the failure.
        message: String,
    },
}

/// Window (taper) applied before the FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Window {
    /// No taper. Exact for sines on a bin centre, large scalloping loss
    /// (up to 36 %) between bins.
    Rectangular,
    /// Periodic Hann window `0.5 - 0.5 cos(2 pi n / N)`. Exact on a bin
    /// centre, up to 15 % scalloping loss between bins.
    Hann,
    /// Five-term flat-top window (HFT90D of Heinzel, Ruediger & Schilling,
    /// 2002: `1 - 1.942604 cos z + 1.340318 cos 2z - 0.440811 cos 3z +
    /// 0.043097 cos 4z`, `z = 2 pi n / N`). A sine reads its amplitude within
    /// 0.05 % anywhere between bins, at the cost of a wide main lobe (lines
    /// closer than about 5 bins merge).
    FlatTop,
}

/// HFT90D cosine-sum coefficients `c0..c4` (signs alternate in the sum).
///
/// The often quoted MATLAB `flattopwin` / SRS set (0.21557895, 0.41663158,
/// 0.277263158, 0.083578947, 0.006947368) has a worst-case amplitude error
/// of about 0.11 % between bins, which misses the 0.1 % target; HFT90D stays
/// within about 0.045 %.
const FLAT_TOP_COEFFS: [f64; 5] = [1.0, 1.942604, 1.340318, 0.440811, 0.043097];

impl Window {
    /// The window's `len` samples (periodic form: sample `n` uses the phase
    /// `2 pi n / len`). An empty vector for `len == 0`.
    pub fn samples(self, len: usize) -> Vec<f64> {
        (0..len).map(|n| self.value(n, len)).collect()
    }

    /// Sample `n` of the periodic window of length `len` (`len > 0`).
    fn value(self, n: usize, len: usize) -> f64 {
        let z = 2.0 * std::f64::consts::PI * n as f64 / len as f64;
        match self {
            Window::Rectangular => 1.0,
            Window::Hann => 0.5 - 0.5 * z.cos(),
            Window::FlatTop => FLAT_TOP_COEFFS
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                    sign * c * (k as f64 * z).cos()
                })
                .sum(),
        }
    }
}

/// A single-sided amplitude spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Bin centre frequencies in Hz, `k * bin_hz` for `k = 0 ..= N / 2`.
    pub freqs_hz: Vec<f64>,
    /// Amplitude of each bin, in the signal's units (a sine of amplitude `a`
    /// on a bin centre reads `a`).
    pub amplitude: Vec<f64>,
    /// Bin spacing in Hz (`sample_rate_hz / N`).
    pub bin_hz: f64,
}

impl Spectrum {
    /// The largest amplitude among the bins whose frequency lies within one
    /// bin spacing of `freq_hz` (`|f_k - freq_hz| <= bin_hz`), for reading
    /// the height of a spectral line whose frequency is known.
    ///
    /// Returns 0.0 when no bin is that close (e.g. `freq_hz` beyond the
    /// Nyquist frequency) or when `freq_hz` is not finite. `freqs_hz` is
    /// assumed sorted ascending, as produced by this module.
    pub fn amplitude_at(&self, freq_hz: f64) -> f64 {
        if !freq_hz.is_finite() || !self.bin_hz.is_finite() {
            return 0.0;
        }
        // A little slack so that a bin exactly one spacing away is not lost
        // to rounding.
        let reach = self.bin_hz.abs() * (1.0 + 1e-9);
        let lo = self.freqs_hz.partition_point(|&f| f < freq_hz - reach);
        let hi = self.freqs_hz.partition_point(|&f| f <= freq_hz + reach);
        let hi = hi.min(self.amplitude.len());
        if lo >= hi {
            return 0.0;
        }
        self.amplitude[lo..hi].iter().copied().fold(0.0, f64::max)
    }

    /// How far the line at `freq_hz` ([`Self::amplitude_at`]) stands above
    /// the background: its amplitude over the median amplitude of the bins
    /// within `span_hz` of it, leaving out those within `exclude_hz`. `None`
    /// when no bin is left to form the background, or it is zero.
    pub fn line_over_background(&self, freq_hz: f64, exclude_hz: f64, span_hz: f64) -> Option<f64> {
        let mut around: Vec<f64> = self
            .freqs_hz
            .iter()
            .zip(&self.amplitude)
            .filter(|(f, _)| {
                let d = (*f - freq_hz).abs();
                d > exclude_hz && d < span_hz
            })
            .map(|(_, a)| *a)
            .collect();
        if around.is_empty() {
            return None;
        }
        around.sort_by(f64::total_cmp);
        let median = around[around.len() / 2];
        (median > 0.0).then(|| self.amplitude_at(freq_hz) / median)
    }
}

/// Amplitude spectrum of `signal` sampled at `sample_rate_hz`.
///
/// The mean is removed, `window` is applied, and the bins are scaled by the
/// window's coherent gain: `2 |X_k| / sum(w)` (no factor 2 for the DC and,
/// for even lengths, the Nyquist bin). A sine of amplitude `a` on a bin
/// centre reads `a` with [`Window::Rectangular`] and [`Window::Hann`]; with
/// [`Window::FlatTop`] it reads `a` within 0.1 % at any frequency (use
/// [`Spectrum::amplitude_at`] to read it).
///
/// For repeated spectra of the same length use [`SpectrumAnalyzer`].
///
/// # Errors
///
/// [`AnalysisError::TooShort`] for fewer than [`MIN_SIGNAL_LEN`] samples,
/// [`AnalysisError::NonPositiveRate`] for a sample rate that is not a finite
/// positive number, [`AnalysisError::NonFinite`] for a NaN or infinite
/// sample.
pub fn amplitude_spectrum(
    signal: &[f64],
    sample_rate_hz: f64,
    window: Window,
) -> Result<Spectrum, AnalysisError> {
    let mut analyzer = SpectrumAnalyzer::new(signal.len(), sample_rate_hz, window)?;
    analyzer.compute(signal)?;
    Ok(analyzer.into_spectrum())
}

/// Checks that a signal of `len` samples is long enough for a spectrum
/// ([`MIN_SIGNAL_LEN`]).
pub(crate) fn check_length(len: usize) -> Result<(), AnalysisError> {
    if len < MIN_SIGNAL_LEN {
        Err(AnalysisError::TooShort {
            len,
            min: MIN_SIGNAL_LEN,
        })
    } else {
        Ok(())
    }
}

/// Checks that a sample rate is a finite positive number.
pub(crate) fn check_rate(sample_rate_hz: f64) -> Result<(), AnalysisError> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::NonPositiveRate {
            rate: sample_rate_hz,
        })
    }
}

/// Checks that every sample is finite.
pub(crate) fn check_finite(signal: &[f64]) -> Result<(), AnalysisError> {
    match signal.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(AnalysisError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Reusable amplitude-spectrum calculator for a fixed signal length, sample
/// rate and window.
///
/// Holds the FFT plan, the window samples and all work buffers, so
/// [`SpectrumAnalyzer::compute`] does not allocate.
pub struct SpectrumAnalyzer {
    fft: Arc<dyn RealToComplex<f64>>,
    sample_rate_hz: f64,
    window: Window,
    taper: Vec<f64>,
    /// `1 / sum(w)`: scale for DC and Nyquist; other bins get twice this.
    inv_window_sum: f64,
    input: Vec<f64>,
    output: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    spectrum: Spectrum,
}

impl fmt::Debug for SpectrumAnalyzer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SpectrumAnalyzer")
            .field("len", &self.input.len())
            .field("sample_rate_hz", &self.sample_rate_hz)
            .field("window", &self.window)
            .finish_non_exhaustive()
    }
}

impl SpectrumAnalyzer {
    /// Plans an FFT of `len` samples at `sample_rate_hz` with `window`.
    ///
    /// # Errors
    ///
    /// [`AnalysisError::TooShort`] for `len < MIN_SIGNAL_LEN`,
    /// [`AnalysisError::NonPositiveRate`] for a sample rate that is not a
    /// finite positive number.
    pub fn new(len: usize, sample_rate_hz: f64, window: Window) -> Result<Self, AnalysisError> {
        check_length(len)?;
        check_rate(sample_rate_hz)?;

        let mut planner = RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(len);
        let taper = window.samples(len);
        let window_sum: f64 = taper.iter().sum();
        let bins = len / 2 + 1;
        let bin_hz = sample_rate_hz / len as f64;
        let spectrum = Spectrum {
            freqs_hz: (0..bins).map(|k| k as f64 * bin_hz).collect(),
            amplitude: vec![0.0; bins],
            bin_hz,
        };
        Ok(Self {
            input: fft.make_input_vec(),
            output: fft.make_output_vec(),
            scratch: fft.make_scratch_vec(),
            fft,
            sample_rate_hz,
            window,
            taper,
            inv_window_sum: 1.0 / window_sum,
            spectrum,
        })
    }

    /// The signal length this analyzer was planned for.
    pub fn signal_len(&self) -> usize {
        self.input.len()
    }

    /// The sample rate in Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The window applied before the FFT.
    pub fn window(&self) -> Window {
        self.window
    }

    /// Computes the amplitude spectrum of `signal` (see
    /// [`amplitude_spectrum`] for the calibration) into the analyzer's own
    /// buffer and returns it. Does not allocate.
    ///
    /// # Errors
    ///
    /// [`AnalysisError::LengthMismatch`] if `signal` does not have the
    /// planned length, [`AnalysisError::NonFinite`] for a NaN or infinite
    /// sample. On error the previous spectrum is left untouched.
    pub fn compute(&mut self, signal: &[f64]) -> Result<&Spectrum, AnalysisError> {
        let len = self.input.len();
        if signal.len() != len {
            return Err(AnalysisError::LengthMismatch {
                expected: len,
                actual: signal.len(),
            });
        }
        check_finite(signal)?;

        let mean = signal.iter().sum::<f64>() / len as f64;
        for ((slot, &v), &w) in self.input.iter_mut().zip(signal).zip(&self.taper) {
            *slot = (v - mean) * w;
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .map_err(|e| AnalysisError::Fft {
                message: e.to_string(),
            })?;

        // Bins that have a negative-frequency twin get the factor 2; DC and
        // (for even lengths) Nyquist do not.
        let nyquist = if len.is_multiple_of(2) {
            Some(len / 2)
        } else {
            None
        };
        for (k, (amp, x)) in self
            .spectrum
            .amplitude
            .iter_mut()
            .zip(&self.output)
            .enumerate()
        {
            let single = k == 0 || Some(k) == nyquist;
            let scale = if single { 1.0 } else { 2.0 };
            *amp = scale * x.norm() * self.inv_window_sum;
        }
        Ok(&self.spectrum)
    }

    /// The most recently computed spectrum (all zeros before the first
    /// successful [`SpectrumAnalyzer::compute`]).
    pub fn spectrum(&self) -> &Spectrum {
        &self.spectrum
    }

    /// Consumes the analyzer and returns the most recently computed
    /// spectrum.
    pub fn into_spectrum(self) -> Spectrum {
        self.spectrum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `amp * sin(2 pi f t + phase)` sampled at `fs`.
    fn sine(len: usize, fs: f64, freq: f64, amp: f64, phase: f64) -> Vec<f64> {
        (0..len)
            .map(|n| amp * (2.0 * PI * freq * n as f64 / fs + phase).sin())
            .collect()
    }

    fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + y).collect()
    }

    #[test]
    fn axis_has_single_sided_bins() {
        for &len in &[8usize, 9, 1000, 1001] {
            let fs = 2000.0;
            let s = amplitude_spectrum(&vec![0.0; len], fs, Window::Hann).unwrap();
            assert_eq!(s.freqs_hz.len(), len / 2 + 1);
            assert_eq!(s.amplitude.len(), len / 2 + 1);
            assert_eq!(s.bin_hz, fs / len as f64);
            for (k, f) in s.freqs_hz.iter().enumerate() {
                assert!((f - k as f64 * fs / len as f64).abs() < 1e-9);
            }
            assert!(s.amplitude.iter().all(|&a| a == 0.0));
        }
    }

    #[test]
    fn window_samples_match_closed_forms() {
        let len = 16;
        let hann = Window::Hann.samples(len);
        assert!(hann[0].abs() < 1e-15);
        assert!((hann[len / 2] - 1.0).abs() < 1e-15);
        assert!((hann[len / 4] - 0.5).abs() < 1e-15);
        // Periodic Hann sums to exactly N / 2.
        assert!((hann.iter().sum::<f64>() - len as f64 / 2.0).abs() < 1e-12);
        // Flat top: sum is N * c0 = N; value at the centre is sum of |c_k|.
        let ft = Window::FlatTop.samples(len);
        assert!((ft.iter().sum::<f64>() - len as f64).abs() < 1e-12);
        let peak: f64 = FLAT_TOP_COEFFS.iter().sum();
        assert!((ft[len / 2] - peak).abs() < 1e-12);
        assert!(Window::Rectangular.samples(5).iter().all(|&w| w == 1.0));
        assert!(Window::Hann.samples(0).is_empty());
    }

    #[test]
    fn on_bin_sine_reads_its_amplitude_rect_and_hann() {
        let (len, fs) = (1024, 2048.0);
        let bin = fs / len as f64;
        let k = 37;
        let a = 2.5;
        let x = sine(len, fs, k as f64 * bin, a, 0.7);
        for window in [Window::Rectangular, Window::Hann] {
            let s = amplitude_spectrum(&x, fs, window).unwrap();
            assert!((s.amplitude[k] - a).abs() < 1e-12, "{window:?}");
            assert!((s.amplitude_at(k as f64 * bin) - a).abs() < 1e-12);
        }
        // Rectangular: all other bins are empty.
        let s = amplitude_spectrum(&x, fs, Window::Rectangular).unwrap();
        for (i, &v) in s.amplitude.iter().enumerate() {
            if i != k {
                assert!(v < 1e-12, "bin {i}: {v}");
            }
        }
        // Hann: the neighbours read a / 2, everything further away nothing.
        let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
        assert!((s.amplitude[k - 1] - a / 2.0).abs() < 1e-12);
        assert!((s.amplitude[k + 1] - a / 2.0).abs() < 1e-12);
        for (i, &v) in s.amplitude.iter().enumerate() {
            if i.abs_diff(k) > 1 {
                assert!(v < 1e-12, "bin {i}: {v}");
            }
        }
    }

    #[test]
    fn on_bin_sine_odd_length() {
        let (len, fs) = (1001, 1001.0);
        let x = sine(len, fs, 100.0, 0.3, 0.0);
        for window in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let s = amplitude_spectrum(&x, fs, window).unwrap();
            let tol = if window == Window::FlatTop {
                1e-9
            } else {
                1e-12
            };
            assert!((s.amplitude[100] - 0.3).abs() < tol, "{window:?}");
        }
    }

    #[test]
    fn flat_top_reads_amplitude_within_0_1_percent_between_bins() {
        let (len, fs) = (4096, 4096.0);
        let a = 1.7;
        for step in 0..=40 {
            let offset = step as f64 / 40.0;
            let f = 500.0 + offset;
            let x = sine(len, fs, f, a, 0.3 + offset);
            let s = amplitude_spectrum(&x, fs, Window::FlatTop).unwrap();
            let read = s.amplitude_at(f);
            assert!(
                (read / a - 1.0).abs() < 1e-3,
                "offset {offset}: read {read}, want {a}"
            );
        }
    }

    #[test]
    fn hann_between_bins_shows_its_scalloping_loss() {
        // Half-bin offset: the closed-form Hann reading is a * 8 / (3 pi)
        // (large-N limit), about 15 % low. FlatTop is not.
        let (len, fs) = (4096, 4096.0);
        let x = sine(len, fs, 300.5, 1.0, 0.0);
        let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
        let want = 8.0 / (3.0 * PI);
        assert!((s.amplitude_at(300.5) - want).abs() < 1e-4);
    }

    #[test]
    fn two_tones_are_read_independently() {
        let (len, fs) = (2000, 1000.0); // bin = 0.5 Hz
        let x = add(
            &sine(len, fs, 50.0, 1.0, 0.1),
            &sine(len, fs, 120.0, 0.3, 1.2),
        );
        let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
        assert!((s.amplitude_at(50.0) - 1.0).abs() < 1e-12);
        assert!((s.amplitude_at(120.0) - 0.3).abs() < 1e-12);
        assert!(s.amplitude_at(80.0) < 1e-12);
        let ft = amplitude_spectrum(&x, fs, Window::FlatTop).unwrap();
        assert!((ft.amplitude_at(50.0) - 1.0).abs() < 1e-9);
        assert!((ft.amplitude_at(120.0) - 0.3).abs() < 1e-9);
    }

    #[test]
    fn dc_offset_is_removed() {
        let (len, fs) = (512, 512.0);
        let x: Vec<f64> = sine(len, fs, 20.0, 1.0, 0.0)
            .iter()
            .map(|v| v + 5.0)
            .collect();
        for window in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let s = amplitude_spectrum(&x, fs, window).unwrap();
            assert!(s.amplitude[0] < 1e-12, "{window:?}: {}", s.amplitude[0]);
            let tol = if window == Window::FlatTop {
                1e-9
            } else {
                1e-12
            };
            assert!((s.amplitude_at(20.0) - 1.0).abs() < tol);
        }
        let constant = amplitude_spectrum(&[3.0; 64], 64.0, Window::Hann).unwrap();
        assert!(constant.amplitude.iter().all(|&a| a < 1e-12));
    }

    #[test]
    fn nyquist_line_is_not_doubled() {
        let len = 64;
        let x: Vec<f64> = (0..len)
            .map(|n| if n % 2 == 0 { 0.4 } else { -0.4 })
            .collect();
        let s = amplitude_spectrum(&x, 64.0, Window::Rectangular).unwrap();
        assert!((s.amplitude[len / 2] - 0.4).abs() < 1e-12);
        assert!((s.amplitude_at(32.0) - 0.4).abs() < 1e-12);
    }

    #[test]
    fn amplitude_at_bounds() {
        let s = Spectrum {
            freqs_hz: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            amplitude: vec![0.0, 5.0, 1.0, 2.0, 7.0],
            bin_hz: 1.0,
        };
        assert_eq!(s.amplitude_at(2.0), 5.0); // bins 1..=3
        assert_eq!(s.amplitude_at(2.5), 2.0); // bins 2..=3
        assert_eq!(s.amplitude_at(3.0), 7.0); // bins 2..=4
        assert_eq!(s.amplitude_at(5.0), 7.0); // bin 4 only
        assert_eq!(s.amplitude_at(5.5), 0.0);
        assert_eq!(s.amplitude_at(-3.0), 0.0);
        assert_eq!(s.amplitude_at(f64::NAN), 0.0);
        assert_eq!(s.amplitude_at(f64::INFINITY), 0.0);
    }

    #[test]
    fn analyzer_reuses_buffers_without_stale_state() {
        let (len, fs) = (256, 256.0);
        let mut an = SpectrumAnalyzer::new(len, fs, Window::Hann).unwrap();
        assert_eq!(an.signal_len(), len);
        assert_eq!(an.sample_rate_hz(), fs);
        assert_eq!(an.window(), Window::Hann);
        assert!(an.spectrum().amplitude.iter().all(|&a| a == 0.0));

        let first = an.compute(&sine(len, fs, 10.0, 2.0, 0.0)).unwrap();
        assert!((first.amplitude_at(10.0) - 2.0).abs() < 1e-12);

        let second = an.compute(&sine(len, fs, 40.0, 0.5, 0.3)).unwrap();
        assert!((second.amplitude_at(40.0) - 0.5).abs() < 1e-12);
        assert!(second.amplitude_at(10.0) < 1e-12);

        // A failed call leaves the previous result alone.
        let mut bad = sine(len, fs, 40.0, 0.5, 0.3);
        bad[3] = f64::NAN;
        assert_eq!(
            an.compute(&bad).unwrap_err(),
            AnalysisError::NonFinite { index: 3 }
        );
        assert!((an.spectrum().amplitude_at(40.0) - 0.5).abs() < 1e-12);
        assert!(format!("{an:?}").contains("SpectrumAnalyzer"));
    }

    #[test]
    fn error_cases() {
        assert_eq!(
            amplitude_spectrum(&[1.0, 2.0, 3.0], 10.0, Window::Hann).unwrap_err(),
            AnalysisError::TooShort { len: 3, min: 4 }
        );
        assert_eq!(
            amplitude_spectrum(&[], 10.0, Window::Hann).unwrap_err(),
            AnalysisError::TooShort { len: 0, min: 4 }
        );
        for rate in [0.0, -1.0, f64::INFINITY] {
            assert_eq!(
                amplitude_spectrum(&[0.0; 8], rate, Window::Hann).unwrap_err(),
                AnalysisError::NonPositiveRate { rate }
            );
        }
        assert!(matches!(
            amplitude_spectrum(&[0.0; 8], f64::NAN, Window::Hann),
            Err(AnalysisError::NonPositiveRate { rate }) if rate.is_nan()
        ));
        let mut x = vec![0.0; 8];
        x[5] = f64::NEG_INFINITY;
        x[6] = f64::NAN;
        assert_eq!(
            amplitude_spectrum(&x, 8.0, Window::Rectangular).unwrap_err(),
            AnalysisError::NonFinite { index: 5 }
        );
        let mut an = SpectrumAnalyzer::new(8, 8.0, Window::FlatTop).unwrap();
        assert_eq!(
            an.compute(&[0.0; 9]).unwrap_err(),
            AnalysisError::LengthMismatch {
                expected: 8,
                actual: 9
            }
        );
        assert_eq!(
            SpectrumAnalyzer::new(2, 8.0, Window::Hann).unwrap_err(),
            AnalysisError::TooShort { len: 2, min: 4 }
        );
        // Messages carry the values.
        let msg = AnalysisError::TooShort { len: 3, min: 4 }.to_string();
        assert!(msg.contains('3') && msg.contains('4'));
    }

    #[test]
    fn line_over_background_is_line_over_the_median_around_it() {
        let freqs_hz: Vec<f64> = (0..200).map(f64::from).collect();
        let mut amplitude = vec![1.0; 200];
        amplitude[100] = 10.0;
        amplitude[120] = 50.0; // a neighbour line does not move the median
        let s = Spectrum {
            freqs_hz,
            amplitude,
            bin_hz: 1.0,
        };
        assert_eq!(s.line_over_background(100.0, 3.0, 40.0), Some(10.0));
        assert_eq!(s.line_over_background(100.0, 3.0, 2.0), None);
    }
}
