//! Cheaper forms of the functions on the step loop's hot path, each with
//! its error bound stated and tested:
//!
//! - [`pow_10_9`]: δ^(10/9), the line-contact law Kb·δ^n of the rollers
//!   (n = 10/9), to within 5.3 units of 2⁻⁵³ (5.9e-16; `powf` is within
//!   about 1);
//! - [`Phasor`]: (cos α, sin α) advanced by a fixed rotation, for angles
//!   that grow at constant speed;
//! - [`rough_atan2`]: an angle to within 0.0039 rad, good enough to start
//!   a search that then checks its neighbours;
//! - [`wrap_to_turn`]: an angle mod 2π without `fmod`;
//! - [`atan`]: atan within 1 ulp, inline (the polar form of the squeeze
//!   film, the test oracle of the dampers' lanes);
//! - [`sincos::sin_cos_lanes`]: sin and cos of a whole array in lane code,
//!   within 2 ulp (2.2e-16 absolute) up to 4e8 rad and libm's beyond (the
//!   speed fluctuation's 32 components and the rotors' and cage's phasors
//!   from the closed form).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

pub(crate) mod atan;
pub mod sincos;
pub use atan::atan;

/// The line-contact exponent n = 10/9 (the presets' `bearing.exponent`).
pub const LINE_CONTACT_EXPONENT: f64 = 10.0 / 9.0;

/// Mantissa cells per octave are 2^CELL_BITS: the series argument stays
/// within |t| ≤ 2^-(CELL_BITS+1) = 1/1024.
const CELL_BITS: u32 = 9;
const CELLS: usize = 1 << CELL_BITS;
const MANTISSA_BITS: u32 = 52;
const MANTISSA_MASK: u64 = (1 << MANTISSA_BITS) - 1;
const EXPONENT_BIAS: i32 = 1023;
const ONE_BITS: u64 = 1.0_f64.to_bits();

/// Octaves of the fast range [2⁻⁶⁴, 1): deformations in metres (the
/// rig's are microns) lie deep inside. Other inputs (and zero, negatives,
/// NaN, ∞) go to `powf`.
const FAST_OCTAVES: usize = 64;
const FAST_MIN_BITS: u64 = ((EXPONENT_BIAS - FAST_OCTAVES as i32) as u64) << MANTISSA_BITS;
const FAST_END_BITS: u64 = ONE_BITS;

/// Taylor coefficients of (1 + t)^(1/9) − 1 = Σ C(1/9, k)·tᵏ, k = 1…4:
/// the first one left out, C(1/9, 5)·t⁵, is below 0.0175·2⁻⁵⁰ = 0.14·2⁻⁵³.
const SERIES: [f64; 4] = [1.0 / 9.0, -4.0 / 81.0, 68.0 / 2187.0, -442.0 / 19683.0];

/// a^(1/9) for a ≥ 1, by Newton's method from above (y⁹ − a is convex, so
/// the iterates fall monotonically onto the root): within an ulp or two,
/// which is all the tables need (see `NinthRootTables`).
const fn ninth_root(a: f64) -> f64 {
    let mut y = a;
    let mut i = 0;
    while i < 200 {
        let y2 = y * y;
        let y8 = (y2 * y2) * (y2 * y2);
        let next = y - (y8 * y - a) / (9.0 * y8);
        if next >= y {
            break;
        }
        y = next;
        i += 1;
    }
    y
}

/// y⁹ in floating point: four roundings, the first three doubled and
/// redoubled by the squarings, so within 8u (u = 2⁻⁵³).
const fn ninth_power(y: f64) -> f64 {
    let y2 = y * y;
    let y4 = y2 * y2;
    y4 * y4 * y
}

/// 2^(r/9), r = 0…8, each the double nearest to it
/// (`tests::octave_roots_are_correctly_rounded`).
const NINTH_ROOT_OF_TWO_POWERS: [f64; 9] = [
    1.0,
    1.080059738892306,
    1.1665290395761165,
    1.2599210498948732,
    1.360790000174377,
    1.4697344922755988,
    1.5874010519681996,
    1.7144879657061456,
    1.851749424574581,
];

/// 2^(e/9) for the fast range's octaves e = −64…−1, index e + 64: 2^q
/// times 2^(r/9), e = 9q + r, so as correctly rounded as the latter.
static OCTAVE_ROOT: [f64; FAST_OCTAVES] = octave_roots();

const fn octave_roots() -> [f64; FAST_OCTAVES] {
    let mut roots = [0.0; FAST_OCTAVES];
    let mut i = 0;
    while i < FAST_OCTAVES {
        let e = i as i32 - FAST_OCTAVES as i32;
        let (q, r) = (e.div_euclid(9), e.rem_euclid(9));
        let two_to_q = f64::from_bits(((EXPONENT_BIAS + q) as u64) << MANTISSA_BITS);
        roots[i] = two_to_q * NINTH_ROOT_OF_TWO_POWERS[r as usize];
        i += 1;
    }
    roots
}

/// The mantissa's share of x^(1/9) = 2^q · 2^(r/9) · r_j · (1 + t)^(1/9),
/// x = 2^(9q + r)·m, m ∈ [1, 2) in cell j. The root r_j need only be near
/// the true root: its companion holds the ratio to its ninth power, so the
/// root's own error cancels and only the companion's rounding (≤ 9u: 8u
/// for the ninth power, u for the quotient) enters, divided by 9.
struct NinthRootTables {
    /// r_j ≈ c_j^(1/9) at the centre c_j = 1 + (j + ½)/2^CELL_BITS of cell j.
    cell_root: [f64; CELLS],
    /// 1/r_j⁹ (≈ 1/c_j), so t = m/r_j⁹ − 1 is small.
    cell_inverse: [f64; CELLS],
}

impl NinthRootTables {
    const fn new() -> Self {
        let mut t = Self {
            cell_root: [0.0; CELLS],
            cell_inverse: [0.0; CELLS],
        };
        let mut j = 0;
        while j < CELLS {
            let centre = 1.0 + (j as f64 + 0.5) / CELLS as f64;
            let root = ninth_root(centre);
            t.cell_root[j] = root;
            t.cell_inverse[j] = 1.0 / ninth_power(root);
            j += 1;
        }
        t
    }
}

static TABLES: NinthRootTables = NinthRootTables::new();

/// x^(10/9) = x·x^(1/9), the line-contact power of the roller law Kb·δ^n.
///
/// With x = 2^e·m, m ∈ [1, 2) in cell j: x^(10/9) = x·2^(e/9)·r_j·
/// (1 + t)^(1/9), t = m/r_j⁹ − 1, |t| ≤ 1/1024, and the series is added to
/// the scale as scale + (scale·t)·S(t), S = ((1 + t)^(1/9) − 1)/t.
///
/// Relative error bound, in u = 2⁻⁵³ ≈ 1.1e-16, for x in [2⁻⁶⁴, 1) (first
/// order): 2^(e/9), u; the companion 1/r_j⁹, u after the division by 9; t,
/// one product, 0.11u; the series cut after t⁴, 0.14u; the scale, two
/// products, 2u; the final addition, u (the roundings inside the series
/// term, a ten-thousandth of the result, are negligible): in all ≤ 5.3u ≈
/// 5.9e-16 (`tests::pow_10_9_within_its_bound` measures it against a
/// double-double residual y⁹/x¹⁰ − 1). This is the power 10/9 itself:
/// `powf` with the configuration's exponent 1.1111111111111112 raises to a
/// number 4.9e-17 larger, which changes the result by 4.9e-17·|ln x|
/// (5.7e-16 at δ = 10 µm). Outside that range, `powf`.
#[inline]
pub fn pow_10_9(x: f64) -> f64 {
    match pow_10_9_in_fast_range(x) {
        (power, true) => power,
        _ => x.powf(LINE_CONTACT_EXPONENT),
    }
}

/// [`pow_10_9`] without its way out to `powf`, for loops that must not
/// hold a call (a call clobbers every floating-point register, so the
/// loop's sums would live on the stack): (x^(10/9), true) for x in the
/// fast range [2⁻⁶⁴, 1), bit for bit [`pow_10_9`]'s, else (a number of no
/// meaning, false), and the caller redoes its work with [`pow_10_9`].
#[inline(always)]
pub fn pow_10_9_in_fast_range(x: f64) -> (f64, bool) {
    let bits = x.to_bits();
    // One unsigned comparison: negatives, NaN and ∞ lie above the range too.
    let fast = bits.wrapping_sub(FAST_MIN_BITS) < FAST_END_BITS - FAST_MIN_BITS;
    // Masked, the indices stay in their tables for any bits.
    let octave = (bits.wrapping_sub(FAST_MIN_BITS) >> MANTISSA_BITS) as usize & (FAST_OCTAVES - 1);
    let cell = ((bits >> (MANTISSA_BITS - CELL_BITS)) as usize) & (CELLS - 1);
    let mantissa = f64::from_bits((bits & MANTISSA_MASK) | ONE_BITS);
    // Grouped for latency (each evaluation of the equations waits on this):
    // t needs one table and one product, the scale runs alongside the
    // series, and Estrin's scheme evaluates S in three levels, not six.
    let t = mantissa * TABLES.cell_inverse[cell] - 1.0;
    let scale = x * (OCTAVE_ROOT[octave] * TABLES.cell_root[cell]);
    let [c1, c2, c3, c4] = SERIES;
    let series = (c1 + c2 * t) + (t * t) * (c3 + c4 * t);
    (scale + (scale * t) * series, fast)
}

/// `angle` mod 2π in [0, 2π), as `rem_euclid(TAU)` but without its `fmod`:
/// within an ulp of `angle` of it (the input's own rounding), for
/// |angle| < 2⁵² rad (beyond, `rem_euclid`).
#[inline]
pub fn wrap_to_turn(angle: f64) -> f64 {
    if angle.abs() >= 4_503_599_627_370_496.0 || angle.is_nan() {
        return far_wrap_to_turn(angle);
    }
    // Whole turns toward zero, then at most one turn of correction.
    let turns = (angle * (1.0 / TAU)) as i64 as f64;
    let wrapped = angle - turns * TAU;
    if wrapped < 0.0 {
        wrapped + TAU
    } else if wrapped >= TAU {
        wrapped - TAU
    } else {
        wrapped
    }
}

/// [`wrap_to_turn`]'s `rem_euclid` for the angles it cannot take, out of
/// line: inlined, LLVM treats the `fmod` under `rem_euclid` as free of side
/// effects and computes it on every call, whatever the branch decides.
#[cold]
#[inline(never)]
fn far_wrap_to_turn(angle: f64) -> f64 {
    angle.rem_euclid(TAU)
}

/// e^{iα} as (cos α, sin α): an angle that can be advanced by a rotation
/// (two products and sums) instead of a new `sin_cos`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phasor {
    /// cos α.
    pub cos: f64,
    /// sin α.
    pub sin: f64,
}

impl Phasor {
    /// e^{iα}, from `sin_cos`.
    #[inline]
    pub fn of_angle(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { cos, sin }
    }

    /// e^{i(α + β)} for `self` = e^{iα}, `by` = e^{iβ}. Each rotation adds
    /// about an ulp of error to the angle and to the magnitude.
    #[inline]
    pub fn rotated(self, by: Self) -> Self {
        Self {
            cos: self.cos * by.cos - self.sin * by.sin,
            sin: self.sin * by.cos + self.cos * by.sin,
        }
    }
}

/// atan2(y, x) to within 0.0039 rad (`tests::rough_atan2_error`), for
/// seeding a search; 0 at the origin. The octant's atan(a), a ∈ [0, 1], is
/// a·(π/4 + 0.273·(1 − a)) (Rajan et al., IEEE SPM 2006).
#[inline]
pub fn rough_atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (small, large) = if ay <= ax { (ay, ax) } else { (ax, ay) };
    if large == 0.0 {
        return 0.0;
    }
    let a = small / large;
    let mut angle = a * (FRAC_PI_4 + 0.273 * (1.0 - a));
    if ay > ax {
        angle = FRAC_PI_2 - angle;
    }
    if x < 0.0 {
        angle = PI - angle;
    }
    if y < 0.0 {
        -angle
    } else {
        angle
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const U: f64 = f64::EPSILON / 2.0;
    const FAST_MIN: f64 = f64::from_bits(FAST_MIN_BITS);
    const FAST_END: f64 = f64::from_bits(FAST_END_BITS);

    /// A double-double number hi + lo, |lo| ≤ ulp(hi)/2.
    #[derive(Clone, Copy)]
    struct Dd(f64, f64);

    impl Dd {
        fn mul(self, b: Dd) -> Dd {
            let p = self.0 * b.0;
            let e = self.0.mul_add(b.0, -p) + (self.0 * b.1 + self.1 * b.0);
            let hi = p + e;
            Dd(hi, e - (hi - p))
        }
        fn pow(self, mut n: u32) -> Dd {
            let (mut base, mut acc) = (self, Dd(1.0, 0.0));
            while n > 0 {
                if n & 1 == 1 {
                    acc = acc.mul(base);
                }
                base = base.mul(base);
                n >>= 1;
            }
            acc
        }
        /// (self − b)/b, to double precision.
        fn relative_to(self, b: Dd) -> f64 {
            let s = self.0 - b.0;
            let bb = s - self.0;
            let err = (self.0 - (s - bb)) + (-b.0 - bb);
            (s + (err + self.1 - b.1)) / b.0
        }
    }

    /// Relative error of y as x^(10/9): y⁹ = x¹⁰ exactly, so the error is
    /// (y⁹/x¹⁰ − 1)/9, with both powers in double-double.
    fn relative_error(x: f64, y: f64) -> f64 {
        Dd(y, 0.0).pow(9).relative_to(Dd(x, 0.0).pow(10)) / 9.0
    }

    /// Log-uniform samples over [lo, hi], plus every mantissa cell's edges
    /// and centre in every octave residue around 1e-6 (the contact range).
    fn samples(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (a, b) = (lo.ln(), hi.ln());
        let mut xs: Vec<f64> = (0..n).map(|_| (a + (b - a) * uniform()).exp()).collect();
        for e in -30..-10 {
            let octave = 2.0_f64.powi(e);
            for j in 0..=2 * CELLS {
                let x = octave * (1.0 + j as f64 / (2 * CELLS) as f64);
                xs.extend([x, x.next_down(), x.next_up()]);
            }
        }
        xs
    }

    #[test]
    fn pow_10_9_within_its_bound() {
        // Bound of the docs: 5.3u, over the fast range; the double-double
        // residual is exact to far below that.
        let mut worst = 0.0_f64;
        for x in samples(FAST_MIN, FAST_END, 400_000) {
            let err = relative_error(x, pow_10_9(x)).abs();
            worst = worst.max(err);
            assert!(err <= 5.3 * U, "x = {x:e}: relative error {err:e}");
        }
        println!("pow_10_9: worst relative error {:.2}u", worst / U);
    }

    #[test]
    fn pow_10_9_agrees_with_powf_over_the_whole_fast_range() {
        // powf is within about an ulp (2u) of x^n for the double n, which
        // exceeds 10/9 by ε = (9n − 10)/9; x^ε = 1 + ε·ln x.
        let (nine_n, rounding) = (
            9.0 * LINE_CONTACT_EXPONENT,
            9.0_f64.mul_add(LINE_CONTACT_EXPONENT, -9.0 * LINE_CONTACT_EXPONENT),
        );
        let excess = ((nine_n - 10.0) + rounding) / 9.0;
        assert!((excess - 4.934e-17).abs() < 1e-20, "{excess:e}");
        for x in samples(FAST_MIN, FAST_END, 200_000) {
            let (fast, libm) = (pow_10_9(x), x.powf(LINE_CONTACT_EXPONENT));
            let tolerance = (5.3 + 2.0) * U + excess * x.ln().abs();
            assert!(
                (fast - libm).abs() <= tolerance * libm,
                "x = {x:e}: {fast:e} vs {libm:e}"
            );
        }
    }

    #[test]
    fn pow_10_9_outside_the_fast_range_is_powf() {
        assert_eq!(FAST_MIN, 2.0_f64.powi(-64));
        assert_eq!(FAST_END, 1.0);
        for x in [
            0.0,
            f64::MIN_POSITIVE,
            1e-310,
            FAST_MIN.next_down(),
            1.0,
            2.0,
            f64::MAX,
            f64::INFINITY,
        ] {
            assert_eq!(pow_10_9(x), x.powf(LINE_CONTACT_EXPONENT), "{x:e}");
        }
        assert!(pow_10_9(-1e-6).is_nan());
        assert!(pow_10_9(f64::NAN).is_nan());
        // Both ends of the fast range are on it.
        for x in [FAST_MIN, FAST_END.next_down()] {
            assert!(relative_error(x, pow_10_9(x)).abs() <= 5.3 * U, "{x:e}");
        }
    }

    #[test]
    fn the_form_without_powf_is_pow_10_9_in_range_and_says_so_outside() {
        // Bit for bit pow_10_9 over the fast range; outside it, `false`
        // (and no panic, whatever the bits: the callers redo with pow_10_9).
        for x in samples(FAST_MIN, FAST_END, 100_000) {
            let (power, fast) = pow_10_9_in_fast_range(x);
            assert!(fast, "{x:e}");
            assert_eq!(power.to_bits(), pow_10_9(x).to_bits(), "{x:e}");
        }
        for x in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            1e-310,
            FAST_MIN.next_down(),
            FAST_END,
            2.0,
            f64::MAX,
            f64::INFINITY,
            -1e-6,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert!(!pow_10_9_in_fast_range(x).1, "{x:e}");
        }
        for x in [FAST_MIN, FAST_END.next_down()] {
            assert!(pow_10_9_in_fast_range(x).1, "{x:e}");
        }
    }

    #[test]
    fn octave_table_is_two_to_the_ninths() {
        // (2^(e/9))⁹ = 2^e to the nine roundings' worth of u it may carry.
        for (i, &root) in OCTAVE_ROOT.iter().enumerate() {
            let e = i as i32 - FAST_OCTAVES as i32;
            let miss = Dd(root, 0.0).pow(9).relative_to(Dd(2.0_f64.powi(e), 0.0));
            assert!(miss.abs() <= 9.0 * U, "2^({e}/9): {miss:e}");
        }
    }

    #[test]
    fn cell_roots_and_companions_within_their_budget() {
        // Roots near the true roots; companions within 9u of the exact
        // ratio to the root's ninth power (the budget of pow_10_9's bound).
        for j in 0..CELLS {
            let centre = 1.0 + (j as f64 + 0.5) / CELLS as f64;
            let root = TABLES.cell_root[j];
            assert!((root - centre.powf(1.0 / 9.0)).abs() <= 4.0 * U);
            let err = Dd(TABLES.cell_inverse[j], 0.0)
                .mul(Dd(root, 0.0).pow(9))
                .relative_to(Dd(1.0, 0.0));
            assert!(err.abs() <= 9.0 * U, "cell {j}: {err:e}");
        }
    }

    #[test]
    fn octave_roots_are_correctly_rounded() {
        // s⁹ − 2^r, exact in double-double, is smallest at the table's value
        // among it and its two neighbours.
        for (r, &root) in NINTH_ROOT_OF_TWO_POWERS.iter().enumerate() {
            let miss = |s: f64| {
                Dd(s, 0.0)
                    .pow(9)
                    .relative_to(Dd((1u32 << r) as f64, 0.0))
                    .abs()
            };
            assert!(miss(root) <= 9.0 * U, "2^({r}/9): {:e}", miss(root));
            assert!(miss(root) < miss(root.next_up()) && miss(root) < miss(root.next_down()));
        }
    }

    #[test]
    fn phasor_rotation_keeps_the_angle() {
        let (start, step) = (0.3_f64, 700.0 * 1.953125e-5 / 2.0);
        let rotation = Phasor::of_angle(step);
        let mut p = Phasor::of_angle(start);
        for k in 1..=512 {
            p = p.rotated(rotation);
            let exact = Phasor::of_angle(start + k as f64 * step);
            assert!((p.cos - exact.cos).abs() < 1e-13 && (p.sin - exact.sin).abs() < 1e-13);
        }
    }

    #[test]
    fn wrap_to_turn_is_rem_euclid_to_an_ulp() {
        let mut seed = 5u64;
        for i in 0..200_000 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let magnitude = 10f64.powf((seed >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 3.0);
            let angle = if i % 2 == 0 { magnitude } else { -magnitude };
            let (fast, exact) = (wrap_to_turn(angle), angle.rem_euclid(TAU));
            assert!((0.0..TAU).contains(&fast), "{angle}: {fast}");
            // Near a whole turn either side is right: compare on the circle.
            let apart = (fast - exact).abs();
            let apart = apart.min(TAU - apart);
            assert!(
                apart <= 2.0 * f64::EPSILON * angle.abs().max(TAU),
                "{angle}: {fast} vs {exact}"
            );
        }
        assert_eq!(wrap_to_turn(0.0), 0.0);
        assert_eq!(wrap_to_turn(TAU), 0.0);
        assert_eq!(wrap_to_turn(1e300), 1e300_f64.rem_euclid(TAU));
    }

    #[test]
    fn rough_atan2_error() {
        let mut worst = 0.0_f64;
        for k in 0..100_000 {
            let angle = -PI + std::f64::consts::TAU * (k as f64 + 0.5) / 100_000.0;
            let (y, x) = angle.sin_cos();
            let err = (rough_atan2(3.0 * y, 3.0 * x) - angle).abs();
            worst = worst.max(err);
        }
        assert!(worst < 0.0039, "worst {worst}");
        assert_eq!(rough_atan2(0.0, 0.0), 0.0);
        assert_eq!(rough_atan2(0.0, 2.0), 0.0);
        assert!((rough_atan2(1.0, -1.0) - 0.75 * PI).abs() < 1e-15);
    }
}
