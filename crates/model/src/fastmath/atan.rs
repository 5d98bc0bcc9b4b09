//! atan without libm: the Cephes rational form (S. L. Moshier, Cephes
//! Math Library `atan.c`, netlib), inline: a call into libm makes the
//! caller spill every live register (all are caller-saved), and glibc's
//! `atan` also saves and restores the rounding mode.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// tan(3π/8): above it atan(a) = π/2 − atan(1/a).
pub(crate) const TAN_3PI_8: f64 = 2.414_213_562_373_095;
/// Between this and tan(3π/8), atan(a) = π/4 + atan((a − 1)/(a + 1)).
pub(crate) const MIDDLE_START: f64 = 0.66;
/// π/2 − (π/2 as f64): the bits the constant leaves out.
const HALF_PI_LOW: f64 = 6.123_233_995_736_766e-17;
/// atan(t) = t + t·z·P(z)/Q(z), z = t², |t| ≤ 0.66 (Cephes' minimax
/// coefficients, S. L. Moshier's `atan.c`), highest power first; Q is
/// monic. The dampers' lanes use them too (`damper::atan_of_ratio`).
pub(crate) const P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136e2,
    -6.485_021_904_942_025e1,
];
pub(crate) const Q: [f64; 5] = [
    2.485_846_490_142_306e1,
    1.650_270_098_316_988e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// atan(x) for every f64, within 1 ulp of the correctly rounded value
/// (`tests::atan_matches_libm`: at most 1 ulp from `f64::atan` over a
/// dense sweep of [−10, 10], logarithmically from 10⁻³⁰⁰ to 10⁶, and at
/// the edges 0, ±0.66, ±1, ±tan(3π/8), huge, ±∞; NaN gives NaN, −0 gives
/// −0). One division on [−0.66, 0.66], two beyond, no table.
#[inline]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    // atan(a) = base + atan(t), t within [−0.4143, 0.66]. Up to 0.66 (the
    // damper's film angle below ε ≈ 0.55, where ε/√(1 − ε²) ≤ 0.66) no
    // reduction: a branch, so that this range does not wait for a division.
    let (t, base, low) = if a <= MIDDLE_START {
        (a, 0.0, 0.0)
    } else {
        reduce_beyond_middle(a)
    };
    let z = t * t;
    // Estrin's scheme: the terms in z, z² and z⁴ side by side.
    let (z2, zq) = (z * z, z * z * (z * z));
    let p = zq * P[0] + z2 * (P[1] * z + P[2]) + (P[3] * z + P[4]);
    let q = zq * (z + Q[0]) + z2 * (Q[1] * z + Q[2]) + (Q[3] * z + Q[4]);
    (base + ((t + t * z * (p / q)) + low)).copysign(x)
}

/// (t, base, low) with atan(a) = base + low + atan(t) for a > 0.66 (or
/// NaN), out of line so that the compiler keeps the branch.
#[cold]
#[inline(never)]
fn reduce_beyond_middle(a: f64) -> (f64, f64, f64) {
    if a > TAN_3PI_8 {
        (-1.0 / a, FRAC_PI_2, HALF_PI_LOW)
    } else {
        ((a - 1.0) / (a + 1.0), FRAC_PI_4, 0.5 * HALF_PI_LOW)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place, for finite same-sign values.
    fn ulps(a: f64, b: f64) -> u64 {
        let (a, b) = (a.to_bits() as i64, b.to_bits() as i64);
        a.abs_diff(b)
    }

    #[test]
    fn atan_matches_libm() {
        let mut worst = (0_u64, 0.0_f64);
        let mut check = |x: f64| {
            let (fast, libm) = (atan(x), x.atan());
            let d = ulps(fast, libm);
            if d > worst.0 {
                worst = (d, x);
            }
            assert!(d <= 1, "atan({x:e}) = {fast:e}, libm {libm:e}: {d} ulp");
        };
        // Dense on [−10, 10] (all three ranges and their joins), then
        // logarithmically out to 10⁶ and in to 10⁻³⁰⁰.
        for k in -2_000_000..=2_000_000 {
            check(f64::from(k) * 5e-6);
        }
        for k in 0..=200_000 {
            let x = 10_f64.powf(-300.0 + 306.0 * f64::from(k) / 200_000.0);
            check(x);
            check(-x);
        }
        for x in [
            0.66,
            0.660_000_000_000_000_1,
            TAN_3PI_8,
            TAN_3PI_8 * (1.0 + f64::EPSILON),
            1.0,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            check(x);
            check(-x);
        }
        assert!(worst.0 <= 1, "worst {} ulp at {:e}", worst.0, worst.1);
    }

    #[test]
    fn atan_edges() {
        assert_eq!(atan(0.0).to_bits(), 0.0_f64.to_bits());
        assert_eq!(atan(-0.0).to_bits(), (-0.0_f64).to_bits());
        assert_eq!(atan(1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(atan(-1.0), -std::f64::consts::FRAC_PI_4);
        assert_eq!(atan(f64::INFINITY), FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -FRAC_PI_2);
        assert_eq!(atan(1e300), FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
    }
}
