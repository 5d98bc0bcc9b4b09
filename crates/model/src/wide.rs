//! Run-time dispatch to the processor's wider vector unit, without
//! `unsafe` in this workspace: the release is built for baseline x86-64
//! (SSE2), and [`Wide::run`] runs a closure compiled a second time with
//! AVX2 and FMA enabled (x86-64-v3) when the processor has them.
//!
//! Everything the closure inlines is compiled for AVX2 inside the
//! dispatched function; a function it calls without inlining runs its
//! baseline code. So the code on the path is `#[inline(always)]` (or small
//! and generic enough to inline), and straight-line loops over fixed-size
//! arrays vectorise four `f64` lanes per instruction instead of two.
//!
//! The arithmetic is unchanged: Rust never contracts `a * b + c` into a
//! fused multiply-add and LLVM reorders no floating-point sum, so a result
//! computed inside [`Wide::run`] is bit for bit the one computed outside it
//! (`sim::tests::the_dispatched_loop_is_bit_identical_to_the_baseline_one`).

/// The processor's AVX2 and FMA (x86-64-v3), when it has them, found once
/// ([`Wide::detect`]) and then carried by whatever runs the hot loop (a
/// [`crate::sim::Simulation`], a filter bank). Copy: it is a token of a
/// property of the processor, nothing more.
#[derive(Debug, Clone, Copy)]
pub struct Wide(#[cfg(target_arch = "x86_64")] Option<pulp::x86::V3>);

impl Wide {
    /// The widest unit this processor has (AVX2 + FMA or none); checks the
    /// CPU's feature flags (cached by the standard library), so cheap, but
    /// meant to be called once per long-lived object, not per call.
    pub fn detect() -> Self {
        Wide(
            #[cfg(target_arch = "x86_64")]
            pulp::x86::V3::try_new(),
        )
    }

    /// The baseline unit only: [`Self::run`] then runs the closure as
    /// compiled for the build's target (to compare the two paths, or to
    /// time the baseline in the same binary).
    pub fn baseline() -> Self {
        Wide(
            #[cfg(target_arch = "x86_64")]
            None,
        )
    }

    /// Whether [`Self::run`] runs its closure compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    pub fn is_wide(self) -> bool {
        self.0.is_some()
    }

    /// Whether [`Self::run`] runs its closure compiled for AVX2: never,
    /// off x86-64.
    #[cfg(not(target_arch = "x86_64"))]
    pub fn is_wide(self) -> bool {
        false
    }

    /// `f()`, compiled for the widest unit found: `f` is inlined into a
    /// function that has the target features, and with it everything `f`
    /// inlines.
    #[inline(always)]
    pub fn run<R>(self, f: impl FnOnce() -> R) -> R {
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = self.0 {
            return v3.vectorize(f);
        }
        f()
    }
}

impl Default for Wide {
    /// [`Wide::detect`].
    fn default() -> Self {
        Self::detect()
    }
}

/// A property of the processor, not of the object carrying it: two
/// objects that differ only in it are equal (their results are the same
/// bits).
impl PartialEq for Wide {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dispatched_sum_is_the_baseline_sum_bit_for_bit() {
        // A length-8 dot product and a sum of squares: vectorised inside
        // `run`, scalar or SSE2 outside, the same order of operations.
        let x: [f64; 8] = std::array::from_fn(|i| 1.0 / (i as f64 + 3.0));
        let y: [f64; 8] = std::array::from_fn(|i| (i as f64 * 0.7).sin());
        let body = || {
            let p: [f64; 8] = std::array::from_fn(|i| x[i] * y[i] + x[i]);
            p.iter().fold(0.0, |s, v| s + v * v)
        };
        let wide = Wide::detect().run(body);
        let baseline = Wide::baseline().run(body);
        assert_eq!(wide.to_bits(), baseline.to_bits());
        assert!(!Wide::baseline().is_wide());
        assert_eq!(Wide::detect(), Wide::baseline());
    }
}
