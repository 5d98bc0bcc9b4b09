//! Two ways to look for a bearing line in a housing accelerometer's
//! signal, as a diagnosis engineer would (Randall & Antoni, MSSP 25 (2011)
//! 485–520):
//!
//! - **plain**: the squared envelope spectrum in a band fixed in advance;
//! - **full**: cepstral pre-whitening (the deterministic part and the
//!   transfer path's colouring flattened, [`cepstral_prewhitening`]), the
//!   band of largest spectral kurtosis ([`kurtogram`]), and the squared
//!   envelope spectrum there.
//!
//! Either reads the line's height over its local floor: its amplitude
//! over the median of the bins between 1 and 10 Hz away.

use super::band::BandAnalyzer;
use super::kurtogram::{kurtogram, BandKurtosis};
use super::spectrum::{AnalysisError, Spectrum};
use super::whitening::cepstral_prewhitening;

/// Bins closer than this to the line are not its floor, Hz.
pub const FLOOR_EXCLUDE_HZ: f64 = 1.0;
/// Bins farther than this from the line are not its floor, Hz.
pub const FLOOR_SPAN_HZ: f64 = 10.0;

/// The height of the line at `line_hz` over its local floor, dB (`None`
/// without a floor).
pub fn height_over_floor_db(s: &Spectrum, line_hz: f64) -> Option<f64> {
    s.line_over_background(line_hz, FLOOR_EXCLUDE_HZ, FLOOR_SPAN_HZ)
        .map(|r| 20.0 * r.log10())
}

/// The plain procedure: the line's height in the squared envelope spectrum
/// of `band_hz`, dB.
///
/// # Errors
///
/// As [`BandAnalyzer::new`] and [`BandAnalyzer::squared_envelope_spectrum`].
pub fn plain_height_db(
    signal: &[f64],
    sample_rate_hz: f64,
    band_hz: (f64, f64),
    line_hz: f64,
) -> Result<Option<f64>, AnalysisError> {
    let s = BandAnalyzer::new(signal, sample_rate_hz)?.squared_envelope_spectrum(band_hz)?;
    Ok(height_over_floor_db(&s, line_hz))
}

/// What the full procedure found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullProcedure {
    /// The band the kurtogram chose.
    pub band: BandKurtosis,
    /// The line's height over its floor there, dB.
    pub height_db: Option<f64>,
}

/// The share of the whitened record left out at either end: the FFT takes
/// the record as periodic, and the jump from its end to its start whitens
/// into an impulse there that a kurtogram would choose.
pub const EDGE_TRIM: f64 = 0.01;

/// The first steps of the full procedure: `signal` pre-whitened with
/// [`EDGE_TRIM`] of it left out at either end, the samples left out at the
/// start, an analyzer of the rest, and the band of the kurtogram over
/// 0 … `top_hz` down to `min_bandwidth_hz`.
///
/// # Errors
///
/// As [`cepstral_prewhitening`] and [`kurtogram`];
/// [`AnalysisError::InvalidBand`] when no band has any energy.
pub fn whitened_band(
    signal: &[f64],
    sample_rate_hz: f64,
    min_bandwidth_hz: f64,
    top_hz: f64,
) -> Result<(Vec<f64>, usize, BandAnalyzer, BandKurtosis), AnalysisError> {
    let mut white = cepstral_prewhitening(signal)?;
    let trim = (EDGE_TRIM * white.len() as f64) as usize;
    white.truncate(white.len() - trim);
    white.drain(..trim);
    let mut analyzer = BandAnalyzer::new(&white, sample_rate_hz)?;
    let band = kurtogram(&mut analyzer, min_bandwidth_hz, top_hz)?
        .best()
        .ok_or(AnalysisError::InvalidBand {
            low_hz: 0.0,
            high_hz: analyzer.nyquist_hz(),
        })?;
    Ok((white, trim, analyzer, band))
}

/// The full procedure: pre-whiten, leave out [`EDGE_TRIM`] of the record
/// at either end, choose the band of the kurtogram over 0 … `top_hz` down
/// to `min_bandwidth_hz`, read the line in its squared envelope spectrum.
///
/// # Errors
///
/// As [`cepstral_prewhitening`], [`kurtogram`] and
/// [`BandAnalyzer::squared_envelope_spectrum`]; [`AnalysisError::InvalidBand`]
/// when no band has any energy.
pub fn full_procedure(
    signal: &[f64],
    sample_rate_hz: f64,
    min_bandwidth_hz: f64,
    top_hz: f64,
    line_hz: f64,
) -> Result<FullProcedure, AnalysisError> {
    let (_, _, mut analyzer, band) =
        whitened_band(signal, sample_rate_hz, min_bandwidth_hz, top_hz)?;
    let s = analyzer.squared_envelope_spectrum((band.low_hz, band.high_hz))?;
    Ok(FullProcedure {
        band,
        height_db: height_over_floor_db(&s, line_hz),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    #[test]
    fn the_full_procedure_finds_impacts_a_fixed_band_of_tones_hides() {
        // Impacts at 31 Hz on average ring a 7 kHz mode under white noise,
        // their intervals jittered by 1 % as a slipping bearing's are (a
        // strictly periodic train would be discrete lines, which
        // pre-whitening flattens with the tones); a fixed 2–4 kHz band full
        // of a strongly amplitude-modulated tone (its own envelope line at
        // 13 Hz) shows the 31 Hz line only through the mode's skirt;
        // pre-whitening and the kurtogram find the mode's band, where the
        // line stands 10 dB higher still.
        let (fs, n) = (25_600.0, 4 * 25_600);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut normal = move || {
            let (u, v): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
            (-2.0 * u.ln()).sqrt() * (TAU * v).cos()
        };
        let mut impacts = vec![0.0];
        while *impacts.last().unwrap() < n as f64 / fs {
            let last = *impacts.last().unwrap();
            impacts.push(last + (1.0 + 0.01 * normal()) / 31.0);
        }
        let (fm, zeta): (f64, f64) = (7_000.0, 0.02);
        let wn = TAU * fm;
        let mut latest = 0;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                while impacts[latest + 1] <= t {
                    latest += 1;
                }
                let tp = t - impacts[latest];
                let ring = (-zeta * wn * tp).exp() * (wn * tp).sin();
                let tone = 20.0 * (1.0 + 0.5 * (TAU * 13.0 * t).cos()) * (TAU * 3_000.0 * t).sin();
                ring + 0.3 * normal() + tone
            })
            .collect();
        let plain = plain_height_db(&x, fs, (2_000.0, 4_000.0), 31.0)
            .unwrap()
            .unwrap();
        let full = full_procedure(&x, fs, 800.0, 0.45 * fs, 31.0).unwrap();
        assert!(
            full.band.low_hz <= fm && fm <= full.band.high_hz,
            "{:?}",
            full.band
        );
        let height = full.height_db.unwrap();
        assert!(height >= 20.0, "full {height:.1} dB");
        assert!(
            height >= plain + 10.0,
            "full {height:.1} dB, plain {plain:.1} dB"
        );
    }
}
