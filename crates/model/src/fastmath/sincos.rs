//! sin and cos of a whole array at once, without libm: straight-line lane
//! code (no branch per lane, no call), so that inside the step loop's
//! AVX2 dispatch ([`crate::wide::Wide`]) it runs four lanes per
//! instruction. The drive's speed fluctuation needs 32 of them per rotor
//! per stage time ([`crate::drive::SpeedFluctuation::apply`]).
//!
//! Cody–Waite reduction by π/2 with a three-part constant (Cephes `sin.c`'s
//! DP1..DP3, doubled), the quadrant from the rounding constant's bits, then
//! Cephes' minimax polynomials for sin and cos on [−π/4, π/4] (S. L.
//! Moshier, Cephes Math Library, netlib) and selects by the quadrant.

use std::f64::consts::FRAC_2_PI;

/// π/2 in three parts: the first two have trailing zero bits (23 and 21
/// significant bits), so `j·PIO2_HI` and `j·PIO2_MID` are exact for
/// j < 2²⁸; what the three leave out of π/2 is 8.5e-32.
const PIO2_HI: f64 = 1.570_796_251_296_997;
const PIO2_MID: f64 = 7.549_789_415_861_596e-8;
const PIO2_LO: f64 = 5.390_302_858_158_119e-15;

/// Up to this |x| the reduction keeps its accuracy: j = round(x·2/π) <
/// 2.6e8 < 2²⁸ (the products above exact), and the part of π/2 left out
/// costs j·8.5e-32 < 2.2e-23 absolute. 4e8 rad is 50 rad/s for 92 days.
/// Beyond it (and for NaN and ±∞) libm's `sin_cos`.
pub const SIN_COS_BOUND: f64 = 4.0e8;

/// 1.5·2⁵²: x + it − it rounds x to the nearest integer (|x| < 2⁵¹), and
/// the low bits of x + it are that integer mod 4 (2⁵¹ is ≡ 0 mod 4).
const ROUNDING: f64 = 6_755_399_441_055_744.0;

/// sin(r) = r + r·z·S(z), z = r², |r| ≤ π/4; highest power first.
const SIN: [f64; 6] = [
    1.589_623_015_765_465_7e-10,
    -2.505_074_776_285_780_7e-8,
    2.755_731_362_138_572_5e-6,
    -1.984_126_982_958_954e-4,
    8.333_333_333_322_118e-3,
    -1.666_666_666_666_663e-1,
];
/// cos(r) = 1 − z/2 + z²·C(z), z = r², |r| ≤ π/4; highest power first.
const COS: [f64; 6] = [
    -1.135_853_652_138_768_2e-11,
    2.087_570_084_197_473e-9,
    -2.755_731_417_929_674e-7,
    2.480_158_728_885_170_5e-5,
    -1.388_888_888_887_305_6e-3,
    4.166_666_666_666_659_3e-2,
];

/// Horner's rule, highest power first (from the first coefficient, not
/// from 0·z + c: LLVM may not drop that multiply, z could be ∞).
#[inline(always)]
fn polynomial(z: f64, coefficients: &[f64; 6]) -> f64 {
    coefficients[1..]
        .iter()
        .fold(coefficients[0], |acc, &c| acc * z + c)
}

/// (sin x, cos x) of every lane: for |x| ≤ [`SIN_COS_BOUND`] within 2 ulp
/// of `f64::sin_cos` (where the value exceeds 1e-3) and 2.3e-16 absolute
/// everywhere (`tests`: 1.2 million points from 1e-3 to the bound and a
/// dense ±20 rad); libm's beyond it and for NaN and ±∞; sin of ±0 or a
/// tiny x is x, its cos 1.
#[inline(always)]
pub fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    let mut all_within = true;
    for i in 0..N {
        all_within &= x[i].abs() <= SIN_COS_BOUND;
        // For NaN, ±∞ and huge lanes the arithmetic below is garbage (not
        // UB, no trap) and the lane is redone by libm.
        let shifted = x[i] * FRAC_2_PI + ROUNDING;
        let quadrant = shifted.to_bits();
        let j = shifted - ROUNDING;
        let r = ((x[i] - j * PIO2_HI) - j * PIO2_MID) - j * PIO2_LO;
        let z = r * r;
        // Where z underflows (r = ±0 or tiny) sin r is r, with its sign
        // (r + r·z·S would turn −0 into +0): a select, not a branch.
        let s = r + r * z * polynomial(z, &SIN);
        let s = if z == 0.0 { r } else { s };
        let c = 1.0 - 0.5 * z + z * z * polynomial(z, &COS);
        // Quadrant q: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s).
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (s_bits, c_bits) = (s.to_bits(), c.to_bits());
        let sin_bits = (s_bits & !swap) | (c_bits & swap);
        let cos_bits = (c_bits & !swap) | (s_bits & swap);
        let sin_sign = (quadrant & 2) << 62;
        let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
        sin[i] = f64::from_bits(sin_bits ^ sin_sign);
        cos[i] = f64::from_bits(cos_bits ^ cos_sign);
    }
    if !all_within {
        outside_bound(x, &mut sin, &mut cos);
    }
    (sin, cos)
}

/// libm for the lanes beyond [`SIN_COS_BOUND`], NaN or ±∞.
#[cold]
#[inline(never)]
fn outside_bound<const N: usize>(x: &[f64; N], sin: &mut [f64; N], cos: &mut [f64; N]) {
    for i in 0..N {
        let within = x[i].abs() <= SIN_COS_BOUND; // false for NaN
        if !within {
            (sin[i], cos[i]) = x[i].sin_cos();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulp of `a` from `b` (same sign assumed near b).
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp
    }

    /// The worst ulp and absolute error against `f64::sin_cos` over `xs`.
    fn worst(xs: &[f64]) -> (f64, f64) {
        let mut worst_ulp: f64 = 0.0;
        let mut worst_abs: f64 = 0.0;
        for chunk in xs.chunks_exact(8) {
            let lanes: [f64; 8] = chunk.try_into().unwrap();
            let (s, c) = sin_cos_lanes(&lanes);
            for i in 0..8 {
                let (ls, lc) = lanes[i].sin_cos();
                // Relative error is meaningful away from the zeros of the
                // function (where libm's own correctly rounded result is
                // not the reference the reduction can reach); absolute
                // everywhere.
                if ls.abs() > 1e-3 {
                    worst_ulp = worst_ulp.max(ulps(s[i], ls));
                }
                if lc.abs() > 1e-3 {
                    worst_ulp = worst_ulp.max(ulps(c[i], lc));
                }
                worst_abs = worst_abs.max((s[i] - ls).abs()).max((c[i] - lc).abs());
            }
        }
        (worst_ulp, worst_abs)
    }

    #[test]
    fn matches_libm_over_the_reachable_range() {
        // Dense on a few turns, then logarithmically up to the bound (the
        // rig's Ωk·t + βk: 50 rad/s for days is ~1e7..1e8), both signs.
        let mut xs: Vec<f64> = (0..400_000)
            .map(|i| -20.0 + 40.0 * i as f64 / 4e5)
            .collect();
        let decades = (SIN_COS_BOUND.log10() + 3.0) / 400_000.0;
        for i in 0..400_000 {
            let x = 10f64.powf(-3.0 + decades * i as f64);
            xs.push(x);
            xs.push(-x * 1.000_000_1);
        }
        let (worst_ulp, worst_abs) = worst(&xs);
        println!("worst {worst_ulp} ulp, {worst_abs:e} absolute");
        assert!(worst_ulp <= 2.0, "{worst_ulp} ulp");
        assert!(worst_abs <= 2.3e-16, "{worst_abs} absolute");
    }

    #[test]
    fn tiny_arguments_are_exact() {
        let xs = [0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324, 1e-9, -1e-9];
        let (s, c) = sin_cos_lanes(&xs);
        for i in 0..xs.len() {
            assert_eq!(s[i].to_bits(), xs[i].to_bits(), "sin {:e}", xs[i]);
            assert_eq!(c[i], 1.0, "cos {:e}", xs[i]);
        }
    }

    #[test]
    fn quadrant_boundaries_and_exact_values() {
        use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
        let xs = [
            FRAC_PI_4,
            -FRAC_PI_4,
            FRAC_PI_2,
            PI,
            -PI,
            1.5 * PI,
            100.0 * PI,
            1.0,
        ];
        let (s, c) = sin_cos_lanes(&xs);
        for i in 0..xs.len() {
            let (ls, lc) = xs[i].sin_cos();
            assert!(
                (s[i] - ls).abs() <= 2.3e-16,
                "sin {}: {} vs {}",
                xs[i],
                s[i],
                ls
            );
            assert!(
                (c[i] - lc).abs() <= 2.3e-16,
                "cos {}: {} vs {}",
                xs[i],
                c[i],
                lc
            );
        }
        // The signs of the quadrants, by hand.
        assert!(s[2] > 0.0 && c[3] < 0.0 && s[5] < 0.0);
    }

    #[test]
    fn beyond_the_bound_and_non_finite_lanes_are_libms() {
        let xs = [
            SIN_COS_BOUND * 1.5,
            -1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            3.0,
            SIN_COS_BOUND,
        ];
        let (s, c) = sin_cos_lanes(&xs);
        for i in [0, 1, 5] {
            assert_eq!((s[i], c[i]), xs[i].sin_cos(), "{:e}", xs[i]);
        }
        for i in 2..5 {
            assert!(s[i].is_nan() && c[i].is_nan(), "{}", xs[i]);
        }
        // The finite lanes in the same array still take the fast path.
        let (ls, lc) = 3.0f64.sin_cos();
        assert!((s[6] - ls).abs() <= 1.2e-16 && (c[6] - lc).abs() <= 1.2e-16);
        let (ls, lc) = SIN_COS_BOUND.sin_cos();
        assert!((s[7] - ls).abs() <= 1.5e-16 && (c[7] - lc).abs() <= 1.5e-16);
    }
}
