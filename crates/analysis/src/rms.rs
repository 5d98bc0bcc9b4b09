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

/// Running sums of an orbit (x, y), for [`orbit_rms`] over any stretch of
/// samples without keeping them: the sweep's windows and the node's status
/// line both read amplitudes this way. Samples are taken relative to an
/// origin near the orbit (its first sample, say), which keeps the sums
/// small and the subtraction in [`Self::rms`] exact to rounding.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OrbitSums {
    n: u64,
    origin: (f64, f64),
    sx: f64,
    sy: f64,
    sq: f64,
}

impl OrbitSums {
    /// Empty sums about `origin`.
    pub fn about(origin: (f64, f64)) -> Self {
        Self {
            origin,
            ..Self::default()
        }
    }

    /// Add one sample. An empty set takes its first sample as origin if it
    /// was made with [`Default`].
    #[inline]
    pub fn add(&mut self, x: f64, y: f64) {
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        self.n += 1;
        self.sx += dx;
        self.sy += dy;
        self.sq += dx * dx + dy * dy;
    }

    /// Add the samples of two equally long slices.
    pub fn add_slices(&mut self, x: &[f64], y: &[f64]) {
        if self.n == 0 && self.origin == (0.0, 0.0) {
            if let (Some(&x0), Some(&y0)) = (x.first(), y.first()) {
                self.origin = (x0, y0);
            }
        }
        for (&a, &b) in x.iter().zip(y) {
            self.add(a, b);
        }
    }

    /// Samples added.
    pub fn len(&self) -> u64 {
        self.n
    }

    /// Whether no sample was added.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The sums of the samples added after `earlier` was taken (a copy of
    /// these sums at that moment).
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            n: self.n - earlier.n,
            origin: self.origin,
            sx: self.sx - earlier.sx,
            sy: self.sy - earlier.sy,
            sq: self.sq - earlier.sq,
        }
    }

    /// Add another set's samples (about any origin).
    pub fn merge(&mut self, other: &Self) {
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            *self = *other;
            return;
        }
        // Shift the other's sums to this origin: d' = d + k.
        let (kx, ky) = (
            other.origin.0 - self.origin.0,
            other.origin.1 - self.origin.1,
        );
        let n = other.n as f64;
        self.sq += other.sq + 2.0 * (kx * other.sx + ky * other.sy) + n * (kx * kx + ky * ky);
        self.sx += other.sx + n * kx;
        self.sy += other.sy + n * ky;
        self.n += other.n;
    }

    /// `sqrt(mean((x − x̄)² + (y − ȳ)²))` of the samples added, as
    /// [`orbit_rms`]; `None` without samples.
    pub fn rms(&self) -> Option<f64> {
        (self.n > 0).then(|| {
            let n = self.n as f64;
            let (mx, my) = (self.sx / n, self.sy / n);
            (self.sq / n - mx * mx - my * my).max(0.0).sqrt()
        })
    }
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

    #[test]
    fn running_sums_agree_with_the_two_pass_formula() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let x: Vec<f64> = (0..3000).map(|_| 1e-3 + 2e-6 * rng.gen::<f64>()).collect();
        let y: Vec<f64> = (0..3000).map(|_| -5e-3 + 3e-6 * rng.gen::<f64>()).collect();
        let whole = orbit_rms(&x, &y).unwrap();
        let mut sums = OrbitSums::default();
        sums.add_slices(&x[..1000], &y[..1000]);
        let at = sums;
        sums.add_slices(&x[1000..], &y[1000..]);
        let tol = 1e-9 * whole;
        assert!((sums.rms().unwrap() - whole).abs() < tol);
        let tail = orbit_rms(&x[1000..], &y[1000..]).unwrap();
        assert!((sums.since(&at).rms().unwrap() - tail).abs() < tol);
        // Merged from two origins, as two meters' sums are.
        let mut a = OrbitSums::default();
        a.add_slices(&x[..1500], &y[..1500]);
        let mut b = OrbitSums::default();
        b.add_slices(&x[1500..], &y[1500..]);
        a.merge(&b);
        assert!((a.rms().unwrap() - whole).abs() < tol);
        assert_eq!(OrbitSums::default().rms(), None);
    }

    #[test]
    fn running_sums_of_a_circle_give_its_radius() {
        let mut s = OrbitSums::about((0.3, 0.4));
        for k in 0..1000 {
            let a = std::f64::consts::TAU * k as f64 / 1000.0;
            s.add(0.3 + 2e-6 * a.cos(), 0.4 + 2e-6 * a.sin());
        }
        assert!((s.rms().unwrap() - 2e-6).abs() < 1e-15);
    }
}
