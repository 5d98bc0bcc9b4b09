//! Reproducible white Gaussian noise.
//!
//! Every channel draws from its own stream of one ChaCha8 generator keyed by
//! the configured seed (`ChaCha8Rng::seed_from_u64(seed)`, then
//! `set_stream(stream)`), so channels are independent of each other and of
//! the order in which they are evaluated, and a run is reproducible sample
//! for sample. The normal deviates come from Marsaglia's polar method,
//! written out here so that the sequence does not depend on a distribution
//! crate's version.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Zero-mean white Gaussian noise of a given standard deviation.
#[derive(Debug, Clone)]
pub struct GaussianNoise {
    rng: ChaCha8Rng,
    sigma: f64,
    spare: Option<f64>,
}

impl GaussianNoise {
    /// Standard deviation `sigma` per sample, from stream `stream` of `seed`.
    pub fn new(seed: u64, stream: u64, sigma: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self {
            rng,
            sigma,
            spare: None,
        }
    }

    /// The standard deviation per sample.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Uniform in (−1, 1), 53 random bits.
    #[inline]
    fn symmetric_uniform(&mut self) -> f64 {
        let u = ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        2.0 * u - 1.0
    }

    /// The next deviate, N(0, sigma²).
    #[inline]
    pub fn sample(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v * self.sigma;
        }
        loop {
            let u = self.symmetric_uniform();
            let v = self.symmetric_uniform();
            let s = u * u + v * v;
            if s < 1.0 && s > 0.0 {
                let m = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(v * m);
                return u * m * self.sigma;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_and_independent_streams() {
        let n = 200_000;
        let mut a = GaussianNoise::new(7, 0, 2.0);
        let mut b = GaussianNoise::new(7, 1, 2.0);
        let (mut sa, mut saa, mut sab, mut s4) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let (x, y) = (a.sample(), b.sample());
            sa += x;
            saa += x * x;
            sab += x * y;
            s4 += x.powi(4);
        }
        let nf = n as f64;
        let var = saa / nf;
        assert!((sa / nf).abs() < 0.02, "mean");
        assert!((var / 4.0 - 1.0).abs() < 0.01, "variance {var}");
        assert!((sab / nf / 4.0).abs() < 0.01, "correlation");
        // Kurtosis of a normal is 3.
        assert!((s4 / nf / (var * var) - 3.0).abs() < 0.05);
    }

    #[test]
    fn same_seed_same_stream_same_sequence() {
        let mut a = GaussianNoise::new(42, 3, 1.0);
        let mut b = GaussianNoise::new(42, 3, 1.0);
        let mut c = GaussianNoise::new(43, 3, 1.0);
        let xa: Vec<f64> = (0..100).map(|_| a.sample()).collect();
        let xb: Vec<f64> = (0..100).map(|_| b.sample()).collect();
        let xc: Vec<f64> = (0..100).map(|_| c.sample()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }
}
