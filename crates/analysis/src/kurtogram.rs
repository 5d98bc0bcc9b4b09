//! The kurtogram (Antoni, MSSP 20 (2006) 282–307; the 1/3-binary tree of
//! the fast kurtogram, MSSP 21 (2007) 108–124): the spectral kurtosis of
//! every band of a tree of bandwidths B/1, B/2, B/3, B/4, B/6, B/8, …
//! (B up to fs/2),
//! each band of a level half overlapping the next, so that the band where
//! impulses ring out of the noise is chosen from the data, not fixed in
//! advance. Computed with ideal (FFT) band-pass filters
//! ([`BandAnalyzer::kurtosis`]).

use super::band::BandAnalyzer;
use super::spectrum::AnalysisError;

/// The narrowest band allowed, in bins: narrower bands have too few
/// independent envelope samples for a kurtosis.
pub const MIN_BAND_BINS: usize = 16;

/// The most bands a kurtogram visits (a bound on its cost): with
/// half-overlapping bands, level d has 2·d − 1 of them.
pub const MAX_BANDS: usize = 4096;

/// One band of the kurtogram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandKurtosis {
    /// Lower edge, Hz.
    pub low_hz: f64,
    /// Upper edge, Hz.
    pub high_hz: f64,
    /// Spectral kurtosis of the band ([`BandAnalyzer::kurtosis`]).
    pub kurtosis: f64,
}

/// Every band visited, widest first.
#[derive(Debug, Clone, PartialEq)]
pub struct Kurtogram {
    /// The bands and their kurtosis.
    pub bands: Vec<BandKurtosis>,
}

impl Kurtogram {
    /// The band of the largest kurtosis.
    pub fn best(&self) -> Option<BandKurtosis> {
        self.bands
            .iter()
            .copied()
            .max_by(|a, b| a.kurtosis.total_cmp(&b.kurtosis))
    }
}

/// The kurtogram of the signal behind `analyzer` over 0 … `top_hz` (the
/// band the signal is good in: below the anti-alias corner, where a
/// whitened signal is only rounding), down to bands no narrower than
/// `min_bandwidth_hz` (at least [`MIN_BAND_BINS`] bins: for an envelope to
/// show a line at f the band must be wider than about 3·f).
///
/// # Errors
///
/// [`AnalysisError::InvalidBand`] for a `top_hz` that is not in
/// (0, rate/2], a minimum bandwidth that is not finite, is narrower than
/// [`MIN_BAND_BINS`] bins, is wider than `top_hz`, or would need more than
/// [`MAX_BANDS`] bands.
pub fn kurtogram(
    analyzer: &mut BandAnalyzer,
    min_bandwidth_hz: f64,
    top_hz: f64,
) -> Result<Kurtogram, AnalysisError> {
    if !(top_hz > 0.0 && top_hz <= analyzer.nyquist_hz()) {
        return Err(AnalysisError::InvalidBand {
            low_hz: 0.0,
            high_hz: top_hz,
        });
    }
    let nyquist = top_hz;
    let refused = AnalysisError::InvalidBand {
        low_hz: 0.0,
        high_hz: min_bandwidth_hz,
    };
    if !(min_bandwidth_hz.is_finite()
        && min_bandwidth_hz >= MIN_BAND_BINS as f64 * analyzer.bin_hz()
        && min_bandwidth_hz <= nyquist)
    {
        return Err(refused);
    }
    // Divisors 1, 2, 3, 4, 6, 8, 12, …: the binary levels and the thirds
    // between them.
    let mut divisors = vec![1usize];
    let mut binary = 2usize;
    while nyquist / binary as f64 >= min_bandwidth_hz {
        divisors.push(binary);
        if nyquist / (binary + binary / 2) as f64 >= min_bandwidth_hz {
            divisors.push(binary + binary / 2);
        }
        binary *= 2;
    }
    let total: usize = divisors.iter().map(|d| 2 * d - 1).sum();
    if total > MAX_BANDS {
        return Err(refused);
    }
    let mut bands = Vec::with_capacity(total);
    for d in divisors {
        let width = nyquist / d as f64;
        for i in 0..(2 * d - 1) {
            let low = 0.5 * width * i as f64;
            let band = (low, low + width);
            if let Some(kurtosis) = analyzer.kurtosis(band)? {
                bands.push(BandKurtosis {
                    low_hz: band.0,
                    high_hz: band.1,
                    kurtosis,
                });
            }
        }
    }
    Ok(Kurtogram { bands })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    #[test]
    fn the_band_where_impacts_ring_is_chosen() {
        // Impacts every 1/37 s ringing a 3.1 kHz mode (ζ = 0.03) under
        // white noise twice their RMS and a strong 1 kHz tone: the best
        // band must contain 3.1 kHz and not the tone, and be kurtic.
        let fs = 16_384.0;
        let n = 32_768;
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (fn_hz, zeta): (f64, f64) = (3100.0, 0.03);
        let wn = TAU * fn_hz;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let ring: Vec<f64> = (0..n)
            .map(|k| {
                let t = (k as f64 / fs) % (1.0 / 37.0);
                (-zeta * wn * t).exp() * (wd * t).sin()
            })
            .collect();
        let rms = (ring.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let x: Vec<f64> = ring
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let t = k as f64 / fs;
                let (u, v): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
                let noise = (-2.0 * u.ln()).sqrt() * (TAU * v).cos();
                r + 2.0 * rms * noise + 20.0 * rms * (TAU * 1000.0 * t).sin()
            })
            .collect();
        let mut analyzer = BandAnalyzer::new(&x, fs).unwrap();
        let k = kurtogram(&mut analyzer, 400.0, fs / 2.0).unwrap();
        let best = k.best().unwrap();
        assert!(best.low_hz <= fn_hz && fn_hz <= best.high_hz, "{best:?}");
        assert!(best.low_hz > 1000.0, "{best:?}");
        assert!(best.kurtosis > 1.0, "{best:?}");
        // The tree: widths fs/2 over 1, 2, 3, 4, 6, 8, 12, 16 (≥ 400 Hz),
        // 2d − 1 half-overlapping bands each.
        let expected: usize = [1, 2, 3, 4, 6, 8, 12, 16].iter().map(|d| 2 * d - 1).sum();
        assert_eq!(k.bands.len(), expected);
    }

    #[test]
    fn too_narrow_a_tree_is_refused() {
        let x: Vec<f64> = (0..4096).map(|k| (k as f64 * 0.3).sin()).collect();
        let mut analyzer = BandAnalyzer::new(&x, 4096.0).unwrap();
        // 1 Hz bins: 16 Hz is the narrowest band allowed.
        assert!(kurtogram(&mut analyzer, 15.0, 2048.0).is_err());
        assert!(kurtogram(&mut analyzer, f64::NAN, 2048.0).is_err());
        assert!(
            kurtogram(&mut analyzer, 64.0, 3000.0).is_err(),
            "above fs/2"
        );
        assert!(
            kurtogram(&mut analyzer, 5000.0, 2048.0).is_err(),
            "wider than the top"
        );
        // Widths 2048/d ≥ 16 Hz: d = 1, 2, 3, 4, 6, …, 96, 128.
        assert_eq!(
            kurtogram(&mut analyzer, 16.0, 2048.0).unwrap().bands.len(),
            874
        );
        // Over 0 … 1024 Hz: one level fewer (d = 1 … 64).
        assert_eq!(
            kurtogram(&mut analyzer, 16.0, 1024.0).unwrap().bands.len(),
            874 - 2 * (96 + 128) + 2
        );
    }
}
