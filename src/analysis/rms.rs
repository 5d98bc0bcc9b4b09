//! Root-mean-square vibration amplitudes.

use super::spectrum::AnalysisError;

/// Mean of a non-empty slice.
fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// RMS orbit amplitude of a disc centre over a window:
/// `sqrt(mean((x - mean x)^2 + (y - mean y)^2))`.
///
/// `x` and `y` are the two lateral displacement coordinates sampled at the
/// same instants, normally over a steady-state window of whole revolutions.
/// A circular orbit of radius `r` gives `r`; an ellipse with semi-axes `a`
/// and `b` gives `sqrt((a^2 + b^2) / 2)`. The static offset of the orbit
/// centre does not count.
///
/// # Errors
///
/// [`AnalysisError::LengthMismatch`] if `x` and `y` differ in length
/// (`expected` is `x.len()`), [`AnalysisError::TooShort`] if they are empty,
/// [`AnalysisError::NonFinite`] with the first index at which `x` or `y`
/// holds a NaN or infinity.
pub fn orbit_rms(x: &[f64], y: &[f64]) -> Result<f64, AnalysisError> {
    if x.len() != y.len() {
        return Err(AnalysisError::LengthMismatch {
            expected: x.len(),
            actual: y.len(),
        });
    }
    if x.is_empty() {
        return Err(AnalysisError::TooShort { len: 0, min: 1 });
    }
    if let Some(index) = x
        .iter()
        .zip(y)
        .position(|(a, b)| !a.is_finite() || !b.is_finite())
    {
        return Err(AnalysisError::NonFinite { index });
    }
    let (mx, my) = (mean(x), mean(y));
    let sum_sq: f64 = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - mx).powi(2) + (b - my).powi(2))
        .sum();
    Ok((sum_sq / x.len() as f64).sqrt())
}

/// RMS of the mean-removed signal: `sqrt(mean((x - mean x)^2))`, i.e. the
/// population standard deviation.
///
/// A sine of amplitude `a` over whole periods gives `a / sqrt(2)`. Returns
/// 0.0 for an empty slice; a NaN or infinite sample makes the result NaN.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let m = mean(x);
    let sum_sq: f64 = x.iter().map(|v| (v - m).powi(2)).sum();
    (sum_sq / x.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, SQRT_2};

    /// Phases of `n` samples covering `periods` whole periods.
    fn phases(n: usize, periods: usize) -> impl Iterator<Item = f64> {
        (0..n).map(move |i| 2.0 * PI * periods as f64 * i as f64 / n as f64)
    }

    #[test]
    fn circle_of_radius_r_gives_r() {
        let r = 37.5e-6;
        let (cx, cy) = (1.0e-3, -2.0e-4); // static offset must not count
        let x: Vec<f64> = phases(720, 3).map(|t| cx + r * t.cos()).collect();
        let y: Vec<f64> = phases(720, 3).map(|t| cy + r * t.sin()).collect();
        let v = orbit_rms(&x, &y).unwrap();
        assert!((v - r).abs() < 1e-12 * r.max(1.0), "{v}");
    }

    #[test]
    fn line_orbit_gives_a_over_sqrt2() {
        let a = 4.0;
        let x: Vec<f64> = phases(1000, 7).map(|t| a * t.cos()).collect();
        let y = vec![0.25; 1000];
        let v = orbit_rms(&x, &y).unwrap();
        assert!((v - a / SQRT_2).abs() < 1e-12);
        assert!((rms(&x) - a / SQRT_2).abs() < 1e-12);
    }

    #[test]
    fn ellipse_gives_quadratic_mean_of_semi_axes() {
        let (a, b) = (3.0, 1.0);
        let x: Vec<f64> = phases(400, 2).map(|t| a * t.cos()).collect();
        let y: Vec<f64> = phases(400, 2).map(|t| b * (t + 0.4).sin()).collect();
        let v = orbit_rms(&x, &y).unwrap();
        assert!((v - ((a * a + b * b) / 2.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn rms_removes_the_mean() {
        let a = 0.2;
        let x: Vec<f64> = phases(256, 5).map(|t| 1.0e6 + a * t.sin()).collect();
        assert!((rms(&x) - a / SQRT_2).abs() < 1e-9);
        // Square wave +-1 around 10: rms 1.
        let sq: Vec<f64> = (0..10)
            .map(|i| if i % 2 == 0 { 11.0 } else { 9.0 })
            .collect();
        assert!((rms(&sq) - 1.0).abs() < 1e-15);
        assert_eq!(rms(&[]), 0.0);
        assert_eq!(rms(&[5.0]), 0.0);
        assert!(rms(&[1.0, f64::NAN]).is_nan());
    }

    #[test]
    fn orbit_errors() {
        assert_eq!(
            orbit_rms(&[1.0, 2.0], &[1.0]).unwrap_err(),
            AnalysisError::LengthMismatch {
                expected: 2,
                actual: 1
            }
        );
        assert_eq!(
            orbit_rms(&[], &[]).unwrap_err(),
            AnalysisError::TooShort { len: 0, min: 1 }
        );
        assert_eq!(
            orbit_rms(&[0.0, 1.0, 2.0], &[0.0, 0.0, f64::INFINITY]).unwrap_err(),
            AnalysisError::NonFinite { index: 2 }
        );
        assert_eq!(
            orbit_rms(&[0.0, f64::NAN, 2.0], &[0.0, 0.0, f64::NAN]).unwrap_err(),
            AnalysisError::NonFinite { index: 1 }
        );
        assert_eq!(orbit_rms(&[2.0], &[3.0]).unwrap(), 0.0);
    }
}
