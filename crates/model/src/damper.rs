//! Squeeze film dampers: the short-bearing, cavitated (π-film) model of
//! PHYSICS.md §4, for any radial and tangential journal velocity.
//!
//! The film integrals I^lm = ∫ sinˡθ cosᵐθ / (1 + ε cos θ)³ dθ over the
//! squeezed half film are evaluated in closed form. With the substitution
//! tan(χ/2) = √((1−ε)/(1+ε))·tan(θ/2) (Booker's), each integrand becomes a
//! trigonometric polynomial in χ, so no quadrature and no loss of accuracy
//! near the wall.

use crate::config::{SfdParams, WallParams};
use crate::fastmath::atan;
use crate::fastmath::atan::{MIDDLE_START, P, Q, TAN_3PI_8};
use crate::positions::MAX_SUPPORTS;
use crate::rig::{Rotor, ShaftPoint, DOF};
use crate::wide::Wide;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The three integrals the short-bearing forces need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilmIntegrals {
    /// I^20 = ∫ sin²θ/(1+ε cosθ)³.
    pub i20: f64,
    /// I^11 = ∫ sinθ cosθ/(1+ε cosθ)³.
    pub i11: f64,
    /// I^02 = ∫ cos²θ/(1+ε cosθ)³.
    pub i02: f64,
}

/// χ(θ), continuous in θ: θ − 2·atan(β sinθ / (1 + β cosθ)), β = ε/(1 + √(1−ε²)).
#[inline]
fn booker_angle(theta: f64, beta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    theta - 2.0 * (beta * s / (1.0 + beta * c)).atan()
}

/// I^lm over [θ1, θ2] for eccentricity ratio 0 ≤ ε < 1.
pub fn film_integrals(eps: f64, theta1: f64, theta2: f64) -> FilmIntegrals {
    let root = (1.0 - eps * eps).sqrt();
    let beta = eps / (1.0 + root);
    let (chi1, chi2) = (booker_angle(theta1, beta), booker_angle(theta2, beta));
    // ∫ sin²χ dχ and ∫ (cos χ − ε)² dχ, antiderivatives.
    let sin2 = |chi: f64| 0.5 * chi - 0.25 * (2.0 * chi).sin();
    let cos2 =
        |chi: f64| (0.5 + eps * eps) * chi + 0.25 * (2.0 * chi).sin() - 2.0 * eps * chi.sin();
    // ∫ sinθ cosθ/(1+ε cosθ)³ dθ = −cos²θ / (2 (1+ε cosθ)²).
    let mixed = |theta: f64| {
        let c = theta.cos();
        let w = 1.0 + eps * c;
        -c * c / (2.0 * w * w)
    };
    let r3 = root * root * root;
    FilmIntegrals {
        i20: (sin2(chi2) - sin2(chi1)) / r3,
        i11: mixed(theta2) - mixed(theta1),
        i02: (cos2(chi2) - cos2(chi1)) / (r3 * root * root),
    }
}

/// I^lm over the half turn [θ1, θ1 + π] from (cos θ1, sin θ1), for
/// 0 ≤ ε < 1: [`film_integrals`] with no angle computed. At the two ends
/// cos θ and sin θ change sign; Booker's χ has, algebraically,
/// cos χ = (cos θ + ε)/(1 + ε cos θ) and sin χ = √(1−ε²)·sin θ/(1 + ε cos θ),
/// and the one angle the antiderivatives need, χ2 − χ1, is
/// π + 2·atan(ε·sin θ1/√(1−ε²)) (PHYSICS.md §4). One `atan`, one `sqrt`
/// and two divisions: this runs for every damper at every RK4 stage.
#[inline]
pub fn half_film_integrals(eps: f64, cos1: f64, sin1: f64) -> FilmIntegrals {
    let ends = HalfTurn {
        eps_sq: eps * eps,
        root: (1.0 - eps * eps).sqrt(),
        eps_cos1: eps * cos1,
        eps_sin1: eps * sin1,
        cos1_sq: cos1 * cos1,
        sin_cos1: sin1 * cos1,
    };
    ends.integrals()
}

/// The half turn's start θ1 as the products the integrals need: none is
/// ε, cos θ1 or sin θ1 alone, so [`SqueezeFilmDamper::force`] forms them
/// from e², x·vx + y·vy and x·vy − y·vx without e's square root.
#[derive(Debug, Clone, Copy)]
struct HalfTurn {
    /// ε².
    eps_sq: f64,
    /// √(1 − ε²).
    root: f64,
    /// ε·cos θ1.
    eps_cos1: f64,
    /// ε·sin θ1.
    eps_sin1: f64,
    /// cos² θ1.
    cos1_sq: f64,
    /// sin θ1·cos θ1.
    sin_cos1: f64,
}

impl HalfTurn {
    /// [`half_film_integrals`] from the products, with the crate's
    /// [`atan`] (the polar form's path; the step loop's is
    /// [`FilmConstants::force`]).
    #[inline(always)]
    fn integrals(self) -> FilmIntegrals {
        let inv_root = 1.0 / self.root;
        let delta_chi = PI + 2.0 * atan(self.eps_sin1 * inv_root);
        let (near, far) = self.ends();
        self.integrals_from(delta_chi, inv_root, 1.0 / (near * far))
    }

    /// 1 + ε cos θ at the two ends, θ1 and θ1 + π.
    #[inline(always)]
    fn ends(self) -> (f64, f64) {
        (1.0 + self.eps_cos1, 1.0 - self.eps_cos1)
    }

    /// The integrals given χ2 − χ1, 1/√(1 − ε²) and 1/((1 + ε cos θ1)(1 −
    /// ε cos θ1)). With w = 1/(1 + ε cos θ) at the ends: sin 2χ =
    /// 2√(1−ε²)·w²·(sin θ cos θ + ε sin θ), and sin χ2 − sin χ1 =
    /// −√(1−ε²)·sin θ1·(w1 + w2).
    #[inline(always)]
    fn integrals_from(self, delta_chi: f64, inv_root: f64, inv_product: f64) -> FilmIntegrals {
        let HalfTurn {
            eps_sq,
            root,
            eps_cos1: _,
            eps_sin1,
            cos1_sq,
            sin_cos1,
        } = self;
        let (near, far) = self.ends();
        let (w1, w2) = (far * inv_product, near * inv_product);
        let (w1_sq, w2_sq) = (w1 * w1, w2 * w2);
        let d_sin2 = 2.0 * root * (w2_sq * (sin_cos1 - eps_sin1) - w1_sq * (sin_cos1 + eps_sin1));
        // −2ε·(sin χ2 − sin χ1).
        let eps_d_sin = 2.0 * root * eps_sin1 * (w1 + w2);
        // −cos²θ/(2(1 + ε cos θ)²) between the ends: (c²/2)·(w1² − w2²).
        let i11 = 0.5 * cos1_sq * (w1_sq - w2_sq);
        let inv_r3 = inv_root * inv_root * inv_root;
        FilmIntegrals {
            i20: (0.5 * delta_chi - 0.25 * d_sin2) * inv_r3,
            i11,
            i02: ((0.5 + eps_sq) * delta_chi + 0.25 * d_sin2 + eps_d_sin)
                * (inv_r3 * inv_root * inv_root),
        }
    }
}

/// Radial and tangential film force for a journal at eccentricity `e`
/// moving with radial speed `e_dot` and tangential speed `e·ψ̇` = `e_psi_dot`.
/// `coeff` = μRL³/cl³, `eps` = e/cl < 1. Returns (Fr, Ft).
pub fn polar_film_force(coeff: f64, eps: f64, e_dot: f64, e_psi_dot: f64) -> (f64, f64) {
    // √(a² + b²), not `hypot`: the speeds are far from over- and underflow.
    let speed = (e_dot * e_dot + e_psi_dot * e_psi_dot).sqrt();
    if speed == 0.0 {
        return (0.0, 0.0);
    }
    // The film is squeezed (∂h/∂t = ė cosθ + eψ̇ sinθ < 0) on the half turn
    // starting at θ1 = β + π/2, β = atan2(eψ̇, ė): (cos θ1, sin θ1) =
    // (−sin β, cos β).
    let i = half_film_integrals(eps, -e_psi_dot / speed, e_dot / speed);
    let fr = -coeff * (i.i02 * e_dot + i.i11 * e_psi_dot);
    let ft = -coeff * (i.i11 * e_dot + i.i20 * e_psi_dot);
    (fr, ft)
}

/// Force of one damper on its journal, with whether it touched the wall.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DamperForce {
    /// x component, N.
    pub fx: f64,
    /// y component, N.
    pub fy: f64,
    /// The journal was past the eccentricity limit (wall contact).
    pub wall_contact: bool,
}

/// One squeeze film damper, its geometry reduced to what the force needs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SqueezeFilmDamper {
    /// μ·R·L³/cl³, N·s/m.
    pub coeff: f64,
    /// Radial clearance cl, m.
    pub clearance: f64,
    /// Eccentricity ratio past which the wall contact takes over.
    pub eps_limit: f64,
    /// Radial stiffness of the wall contact, N/m.
    pub wall_stiffness: f64,
}

impl SqueezeFilmDamper {
    /// From the configuration.
    pub fn new(p: &SfdParams, wall: &WallParams) -> Self {
        Self {
            coeff: p.viscosity * p.journal_radius * p.land_length.powi(3) / p.clearance.powi(3),
            clearance: p.clearance,
            eps_limit: wall.eccentricity_limit,
            wall_stiffness: wall.contact_stiffness,
        }
    }

    /// The wall's radius when nothing has pushed it out: ε_lim·cl, m.
    pub fn nominal_wall(&self) -> f64 {
        self.eps_limit * self.clearance
    }

    /// Film force on a journal at (x, y) moving at (vx, vy), fixed frame,
    /// with the damper wall at radius `wall` (≥ [`Self::nominal_wall`]; see
    /// PHYSICS.md §8.2 for why it can lie further out after a switch-on).
    ///
    /// Past the eccentricity limit the film integrals are held at the limit
    /// (they diverge at ε = 1); past the wall a stiff radial spring
    /// −k_wall·(e − wall) models the journal meeting the housing: the force
    /// stays finite for any state, and the contact is reported. The step
    /// loop computes the same formula for all dampers at once
    /// ([`DamperBank`]).
    #[inline]
    pub fn force(&self, x: f64, y: f64, vx: f64, vy: f64, wall: f64) -> DamperForce {
        FilmConstants::of(self).force(Journal { x, y, vx, vy, wall })
    }

    /// An upper bound on the film's damping coefficient (N·s/m) at
    /// eccentricity ratio `eps` (held at the limit beyond it), for any
    /// direction of motion: the largest eigenvalue of the film's 2×2
    /// damping matrix coeff·[[I02, I11], [I11, I20]] is at most its trace,
    /// and the trace over the squeezed half is at most the whole turn,
    /// ∫ dθ/(1 + ε cos θ)³ = π(2 + ε²)/(1 − ε²)^(5/2).
    #[inline]
    pub fn damping_bound(&self, eps: f64) -> f64 {
        let eps = eps.min(self.eps_limit);
        let one = 1.0 - eps * eps;
        self.coeff * PI * (2.0 + eps * eps) / (one * one * one.sqrt())
    }

    /// Elastic energy stored in the wall contact, J, for a journal at
    /// radius `e` with the wall at `wall`.
    #[inline]
    pub fn wall_energy(&self, e: f64, wall: f64) -> f64 {
        let penetration = (e - wall).max(0.0);
        0.5 * self.wall_stiffness * penetration * penetration
    }
}

/// A journal as a damper sees it: offset (x, y) and velocity (vx, vy) in
/// the fixed frame, m and m/s, with its damper's wall at radius `wall`, m.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Journal {
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    wall: f64,
}

/// One damper's constants as [`FilmConstants::force`] uses them, the
/// divisions and products of the configuration taken once.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FilmConstants {
    /// μRL³/cl³, N·s/m.
    coeff: f64,
    /// 1/cl, 1/m.
    inv_clearance: f64,
    /// 1/cl², 1/m².
    inv_clearance_sq: f64,
    /// Where a centred journal is taken to be: 1e-12·cl, m.
    centre: f64,
    /// centre², m².
    centre_sq: f64,
    /// ε_lim.
    eps_limit: f64,
    /// ε_lim².
    limit_sq: f64,
    /// k_wall, N/m.
    wall_stiffness: f64,
}

impl FilmConstants {
    fn of(d: &SqueezeFilmDamper) -> Self {
        let inv_clearance = 1.0 / d.clearance;
        let centre = 1e-12 * d.clearance;
        Self {
            coeff: d.coeff,
            inv_clearance,
            inv_clearance_sq: inv_clearance * inv_clearance,
            centre,
            centre_sq: centre * centre,
            eps_limit: d.eps_limit,
            limit_sq: d.eps_limit * d.eps_limit,
            wall_stiffness: d.wall_stiffness,
        }
    }

    /// [`SqueezeFilmDamper::force`] as straight-line arithmetic: every
    /// branch of the model (a journal at rest or at the centre, ε held at
    /// the limit, the wall contact, the atan's range) is a select, so that
    /// the dampers of a [`DamperBlock`] run as the lanes of vector
    /// instructions.
    ///
    /// The film in the fixed frame, without the journal's polar
    /// coordinates: with s = x·vx + y·vy = e·ė and c = x·vy − y·vx = e·eψ̇,
    /// the polar force Fr·u + Ft·u⊥ (u = (x, y)/e) is
    /// −(μRL³/cl³)/e²·[(I02·s + I11·c)·(x, y) + (I11·s + I20·c)·(−y, x)],
    /// and the half turn's products are ε·(cos θ1, sin θ1) =
    /// (−c, s)·(ε/e)/|v| and (cos² θ1, sin θ1 cos θ1) = (c², −s·c)/(e²·|v|²)
    /// (PHYSICS.md §4).
    ///
    /// Three square roots and three divisions: 1/(e²·|v|²) gives 1/e² and
    /// 1/|v|² (and with |v|, 1/|v|), 1/(√(1 − ε²)·(1 − ε² cos² θ1)) gives
    /// 1/√(1 − ε²) and the ends' 1/(1 ± ε cos θ1), and the atan takes one
    /// ([`atan_of_ratio`]). The first division waits on no root: the roots
    /// and it run side by side, and every later step of the force waits on
    /// them (the latency of the chain, not the count of operations, sets
    /// the cost of an evaluation).
    #[inline(always)]
    fn force(self, j: Journal) -> DamperForce {
        let e_sq = j.x * j.x + j.y * j.y;
        let wall_contact = e_sq > j.wall * j.wall;
        // √(a² + b²), not `hypot`: speeds and offsets are far from over-
        // and underflow, and libm's `hypot` costs several times more.
        // Below 1e-100 m/s the journal is at rest: s = c = 0 then, and
        // the film force is exactly zero.
        let speed_sq = larger(j.vx * j.vx + j.vy * j.vy, SPEED_SQ_AT_REST);
        let speed = speed_sq.sqrt();
        // Centred journal: any direction gives the same (isotropic) film;
        // (x, y) taken a millionth of a micron out along x. (The wall,
        // ≥ ε_lim·cl, lies far outside: a contact is never centred.)
        let off_centre = e_sq > self.centre_sq;
        let x = if off_centre { j.x } else { self.centre };
        let y = if off_centre { j.y } else { 0.0 };
        let e_sq = larger(e_sq, self.centre_sq);
        let e = e_sq.sqrt();
        let to_inverses = 1.0 / (e_sq * speed_sq);
        let (inv_e_sq, inv_speed_sq) = (to_inverses * speed_sq, to_inverses * e_sq);
        let inv_speed = speed * inv_speed_sq;
        let inv_e = e * inv_e_sq;
        // ε held at the limit: ε/e is 1/cl, or ε_lim/e beyond it.
        let eps_sq = smaller(e_sq * self.inv_clearance_sq, self.limit_sq);
        let eps_per_e = smaller(self.eps_limit * inv_e, self.inv_clearance);
        let (s, c) = (x * j.vx + y * j.vy, x * j.vy - y * j.vx);
        let eps_over_speed = eps_per_e * inv_speed;
        let trig = inv_e_sq * inv_speed_sq;
        let half = HalfTurn {
            eps_sq,
            root: (1.0 - eps_sq).sqrt(),
            eps_cos1: -c * eps_over_speed,
            eps_sin1: s * eps_over_speed,
            cos1_sq: c * c * trig,
            sin_cos1: -(s * c) * trig,
        };
        let (near, far) = half.ends();
        let product = near * far;
        let to_inverses = 1.0 / (half.root * product);
        let (inv_root, inv_product) = (to_inverses * product, to_inverses * half.root);
        // χ2 − χ1 = π + 2·atan(ε·sin θ1/√(1 − ε²)).
        let delta_chi = PI + 2.0 * atan_of_ratio(half.eps_sin1, half.root);
        let i = half.integrals_from(delta_chi, inv_root, inv_product);
        let radial = i.i02 * s + i.i11 * c;
        let tangential = i.i11 * s + i.i20 * c;
        let scale = -self.coeff * inv_e_sq;
        // Past the wall, −k_wall·(e − wall) along (x, y)/e: zero inside.
        let push = -self.wall_stiffness * larger(e - j.wall, 0.0) * inv_e;
        DamperForce {
            fx: scale * (radial * x - tangential * y) + push * x,
            fy: scale * (radial * y + tangential * x) + push * y,
            wall_contact,
        }
    }
}

/// |v|² below which a journal counts as at rest, m²/s²: large enough that
/// 1/(e²·|v|²) stays finite at the centre (e = 1e-12·cl: 1/(4e-32·1e-200)
/// = 2.5e231).
const SPEED_SQ_AT_REST: f64 = 1e-200;

/// atan(n/d) for d > 0 with one division and no branch: Cephes' range
/// reduction and rational form (as [`fastmath::atan`](crate::fastmath::atan))
/// with the reduced argument t = num/den kept as a fraction, (num, den) =
/// (|n|, d), (|n| − d, |n| + d) or (−d, |n|) chosen by selects, and
/// t·(1 + z·P(z)/Q(z)) = num·(Q̃ + N·P̃)/(den·Q̃), where N = num², D = den²
/// and P̃ = D⁴·P(N/D), Q̃ = D⁵·Q(N/D) are homogeneous in N and D.
#[inline(always)]
fn atan_of_ratio(n: f64, d: f64) -> f64 {
    let a = n.abs();
    let beyond = a > TAN_3PI_8 * d;
    let middle = a > MIDDLE_START * d;
    let (num, den) = (
        a - if middle { d } else { 0.0 },
        d + if middle { a } else { 0.0 },
    );
    let (num, den) = if beyond { (-d, a) } else { (num, den) };
    let base = if beyond {
        FRAC_PI_2
    } else if middle {
        FRAC_PI_4
    } else {
        0.0
    };
    let (u, w) = (num * num, den * den);
    let (u2, uw, w2) = (u * u, u * w, w * w);
    let w3 = w2 * w;
    let (p, q) = (P, Q);
    let p_tilde = u2 * (p[0] * u2 + p[1] * uw + p[2] * w2) + w3 * (p[3] * u + p[4] * w);
    let q_tilde = u2 * u * (u2 + q[0] * uw + q[1] * w2) + w3 * (q[2] * u2 + q[3] * uw + q[4] * w2);
    let reduced = num * (q_tilde + u * p_tilde) / (den * q_tilde);
    (base + reduced).copysign(n)
}

/// Dampers computed side by side: the lanes of one block (two SSE2
/// vectors, one AVX2 vector).
pub const DAMPER_LANES: usize = 4;

/// Blocks of [`DAMPER_LANES`] that hold [`MAX_SUPPORTS`] dampers.
const DAMPER_BLOCKS: usize = MAX_SUPPORTS.div_ceil(DAMPER_LANES);

/// The wall of a lane that holds no damper, m: far outside its journal,
/// which stays at the centre.
const IDLE_LANE_WALL: f64 = 1.0;

/// One f64 per lane.
type Lanes = [f64; DAMPER_LANES];

/// The larger of a and b, as one `maxpd` (`f64::max` adds NaN handling
/// that no value here needs).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// The smaller of a and b, as one `minpd`.
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Up to [`DAMPER_LANES`] dampers, one a lane, as arrays (struct of
/// arrays): their constants and where their journals sit on the shafts,
/// so that one loop over the lanes, journal kinematics and film alike,
/// compiles to vector instructions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct DamperBlock {
    coeff: Lanes,
    inv_clearance: Lanes,
    inv_clearance_sq: Lanes,
    centre: Lanes,
    centre_sq: Lanes,
    eps_limit: Lanes,
    limit_sq: Lanes,
    wall_stiffness: Lanes,
    /// The journal's signed axial position on its rotor, m.
    axial: Lanes,
    /// 1 if the journal is on the LP rotor, else 0 (and so `hp_weight`):
    /// the lane's (x, y) = 1·(on its rotor) + 0·(on the other), exactly.
    lp_weight: Lanes,
    hp_weight: Lanes,
    /// Lane l's force as generalised forces: entry j of q gets
    /// `gen_weight[l][j]`·(fx for j mod 4 ∈ {0, 3}, else fy) where
    /// `gen_touch[l][j]` is 1 (its rotor's x, y, θx, θy: weights 1, 1,
    /// −a, a), else −0.0, which leaves any sum as it is. A float: a
    /// vector compare, not a byte load per entry.
    gen_weight: [Lanes8; DAMPER_LANES],
    gen_touch: [Lanes8; DAMPER_LANES],
}

/// One f64 per generalised coordinate.
type Lanes8 = [f64; DOF];

impl DamperBlock {
    /// Lanes of `dampers` at `points` (at most [`DAMPER_LANES`]); the
    /// lanes beyond hold a harmless damper on no rotor (its journal stays
    /// at rest at the centre and gets no force).
    fn new(dampers: &[SqueezeFilmDamper], points: &[ShaftPoint]) -> Self {
        const FILLER: SqueezeFilmDamper = SqueezeFilmDamper {
            coeff: 0.0,
            clearance: 1.0,
            eps_limit: 0.5,
            wall_stiffness: 0.0,
        };
        let mut block = Self::default();
        for l in 0..DAMPER_LANES {
            let k = FilmConstants::of(dampers.get(l).unwrap_or(&FILLER));
            block.coeff[l] = k.coeff;
            block.inv_clearance[l] = k.inv_clearance;
            block.inv_clearance_sq[l] = k.inv_clearance_sq;
            block.centre[l] = k.centre;
            block.centre_sq[l] = k.centre_sq;
            block.eps_limit[l] = k.eps_limit;
            block.limit_sq[l] = k.limit_sq;
            block.wall_stiffness[l] = k.wall_stiffness;
            if let (Some(point), true) = (points.get(l), l < dampers.len()) {
                block.axial[l] = point.axial;
                let on_lp = point.rotor == Rotor::Lp;
                block.lp_weight[l] = if on_lp { 1.0 } else { 0.0 };
                block.hp_weight[l] = if on_lp { 0.0 } else { 1.0 };
                let base = point.rotor.base();
                let weights = [1.0, 1.0, -point.axial, point.axial];
                block.gen_weight[l][base..base + 4].copy_from_slice(&weights);
                block.gen_touch[l][base..base + 4].copy_from_slice(&[1.0; 4]);
            }
        }
        block
    }

    /// The force of each lane's damper on its journal at coordinates `q`
    /// and velocities `v`, the walls at `walls`: one loop over the lanes.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // a dozen parallel arrays, one index
    fn forces(&self, q: &[f64; DOF], v: &[f64; DOF], walls: &Lanes) -> ForceLanes {
        let mut f = ForceLanes::default();
        for l in 0..DAMPER_LANES {
            let (w_lp, w_hp) = (self.lp_weight[l], self.hp_weight[l]);
            let on = |rotor| ShaftPoint {
                rotor,
                axial: self.axial[l],
            };
            let (lp, hp) = (on(Rotor::Lp), on(Rotor::Hp));
            let blend = |(lx, ly): (f64, f64), (hx, hy): (f64, f64)| {
                (lx * w_lp + hx * w_hp, ly * w_lp + hy * w_hp)
            };
            let (x, y) = blend(lp.of(q), hp.of(q));
            let (vx, vy) = blend(lp.of(v), hp.of(v));
            let lane = FilmConstants {
                coeff: self.coeff[l],
                inv_clearance: self.inv_clearance[l],
                inv_clearance_sq: self.inv_clearance_sq[l],
                centre: self.centre[l],
                centre_sq: self.centre_sq[l],
                eps_limit: self.eps_limit[l],
                limit_sq: self.limit_sq[l],
                wall_stiffness: self.wall_stiffness[l],
            }
            .force(Journal {
                x,
                y,
                vx,
                vy,
                wall: walls[l],
            });
            f.fx[l] = lane.fx;
            f.fy[l] = lane.fy;
            f.wall_contact[l] = lane.wall_contact;
        }
        f
    }

    /// The lanes `on` of `f` added to the generalised forces `gen`, lane
    /// by lane in lane order, as [`ShaftPoint::generalised`] adds them
    /// (−a·fy added, not a·fy subtracted: the same bits; −0.0 where a
    /// lane touches nothing): the eight sums as two vectors, in registers,
    /// no branch.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // parallel lanes, one index
    fn add_generalised(&self, f: &ForceLanes, on: &[bool; DAMPER_LANES], gen: &mut [f64; DOF]) {
        let mut sum = *gen;
        for l in 0..DAMPER_LANES {
            let (weight, touch) = (&self.gen_weight[l], &self.gen_touch[l]);
            let (fx, fy) = (f.fx[l], f.fy[l]);
            let force = [fx, fy, fy, fx, fx, fy, fy, fx];
            for j in 0..DOF {
                let part = weight[j] * force[j];
                sum[j] += if (touch[j] > 0.0) & on[l] { part } else { -0.0 };
            }
        }
        *gen = sum;
    }
}

/// The forces of a block, one a lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct ForceLanes {
    fx: Lanes,
    fy: Lanes,
    wall_contact: [bool; DAMPER_LANES],
}

/// Up to [`MAX_SUPPORTS`] dampers, in support order, each at its support
/// point, evaluated together: [`DAMPER_LANES`] to a block, each block one
/// loop of straight-line code over its lanes (the presets' three dampers
/// are one block); for each damper the formula of
/// [`SqueezeFilmDamper::force`], bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamperBank {
    blocks: [DamperBlock; DAMPER_BLOCKS],
    /// How many dampers (≤ [`MAX_SUPPORTS`]).
    len: usize,
    wide: Wide,
}

impl DamperBank {
    /// The first [`MAX_SUPPORTS`] of `dampers`, in their order, damper i
    /// acting at `points[i]` (as many as dampers).
    pub fn new(dampers: &[SqueezeFilmDamper], points: &[ShaftPoint]) -> Self {
        let len = dampers.len().min(points.len()).min(MAX_SUPPORTS);
        let mut blocks = [DamperBlock::default(); DAMPER_BLOCKS];
        for (b, block) in blocks.iter_mut().enumerate() {
            let lanes = (b * DAMPER_LANES).min(len)..((b + 1) * DAMPER_LANES).min(len);
            *block = DamperBlock::new(&dampers[lanes.clone()], &points[lanes]);
        }
        Self {
            blocks,
            len,
            wide: Wide::detect(),
        }
    }

    /// The number of dampers.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the bank holds no damper.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The force of each damper switched on (`on[i]`) on its journal, the
    /// rotors at coordinates `q` and velocities `v` and damper i's wall at
    /// `walls[i]`; [`BankForces::each`] hands them out. Entries of `on`
    /// and `walls` past the bank's dampers are ignored.
    pub fn forces(&self, q: &[f64; DOF], v: &[f64; DOF], walls: &[f64], on: &[bool]) -> BankForces {
        let mut lane_walls = [IDLE_LANE_WALL; MAX_SUPPORTS];
        let mut lane_on = [false; MAX_SUPPORTS];
        for i in 0..self.len {
            lane_walls[i] = walls.get(i).copied().unwrap_or(IDLE_LANE_WALL);
            lane_on[i] = on.get(i) == Some(&true);
        }
        let mut gen = [0.0; DOF];
        self.add_forces::<true>(q, v, &lane_walls, &lane_on, &mut gen)
    }

    /// [`Self::forces`], each added to the generalised forces `gen` in
    /// support order as [`ShaftPoint::generalised`] adds it (the same
    /// bits), with `walls` and `on` as fixed arrays (a [`PerSupport`]'s
    /// [`padded`](crate::PerSupport::padded) slots; `on` false past the bank's
    /// dampers, whose lanes then get no force whatever their wall). The
    /// forces come back only with `KEEP` (else every block is `None`):
    /// the stages of a step, which keep none, store none. With no damper
    /// on this costs a test.
    ///
    /// [`PerSupport`]: crate::PerSupport
    #[inline(always)]
    pub fn add_forces<const KEEP: bool>(
        &self,
        q: &[f64; DOF],
        v: &[f64; DOF],
        walls: &[f64; MAX_SUPPORTS],
        on: &[bool; MAX_SUPPORTS],
        gen: &mut [f64; DOF],
    ) -> BankForces {
        if !on.contains(&true) {
            return BankForces {
                blocks: [None; DAMPER_BLOCKS],
            };
        }
        // Compiled for AVX2 where the processor has it (inlined into a step
        // loop that already is), else out of line as well: inline in the
        // baseline step, the blocks would take the registers of its other
        // work. The same IEEE operations either way, so the same bits.
        if self.wide.is_wide() {
            return self.wide.run(
                #[inline(always)]
                || self.blocks_on::<KEEP>(q, v, walls, on, gen),
            );
        }
        self.blocks_on_baseline::<KEEP>(q, v, walls, on, gen)
    }

    /// [`Self::blocks_on`] compiled for the build's target, out of line
    /// as the dispatched one is.
    #[inline(never)]
    fn blocks_on_baseline<const KEEP: bool>(
        &self,
        q: &[f64; DOF],
        v: &[f64; DOF],
        walls: &[f64; MAX_SUPPORTS],
        on: &[bool; MAX_SUPPORTS],
        gen: &mut [f64; DOF],
    ) -> BankForces {
        self.blocks_on::<KEEP>(q, v, walls, on, gen)
    }

    /// The blocks with a damper on: fixed-size lanes, no slicing.
    #[inline(always)]
    fn blocks_on<const KEEP: bool>(
        &self,
        q: &[f64; DOF],
        v: &[f64; DOF],
        walls: &[f64; MAX_SUPPORTS],
        on: &[bool; MAX_SUPPORTS],
        gen: &mut [f64; DOF],
    ) -> BankForces {
        const SLOTS: usize = DAMPER_BLOCKS * DAMPER_LANES;
        let mut lane_walls = [IDLE_LANE_WALL; SLOTS];
        let mut lane_on = [false; SLOTS];
        lane_walls[..MAX_SUPPORTS].copy_from_slice(walls);
        lane_on[..MAX_SUPPORTS].copy_from_slice(on);
        let mut computed = BankForces {
            blocks: [None; DAMPER_BLOCKS],
        };
        for (b, (block, out)) in self.blocks.iter().zip(&mut computed.blocks).enumerate() {
            let lanes = b * DAMPER_LANES..(b + 1) * DAMPER_LANES;
            let block_on: [bool; DAMPER_LANES] =
                lane_on[lanes.clone()].try_into().expect("a block's lanes");
            if !block_on.contains(&true) {
                continue;
            }
            let block_walls: Lanes = lane_walls[lanes].try_into().expect("a block's lanes");
            let f = block.forces(q, v, &block_walls);
            block.add_generalised(&f, &block_on, gen);
            if KEEP {
                *out = Some(f);
            }
        }
        computed
    }
}

/// The forces of the dampers of a [`DamperBank`], each block's if any of
/// its dampers was on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BankForces {
    blocks: [Option<ForceLanes>; DAMPER_BLOCKS],
}

impl BankForces {
    /// `each(i, force)` for every damper i switched on (`on[i]`, as
    /// passed to [`DamperBank::forces`]), in ascending i.
    #[inline(always)]
    pub fn each(&self, on: &[bool], mut each: impl FnMut(usize, DamperForce)) {
        for (b, block) in self.blocks.iter().enumerate() {
            let Some(lanes) = block else {
                continue;
            };
            for l in 0..DAMPER_LANES {
                let i = b * DAMPER_LANES + l;
                if on.get(i) == Some(&true) {
                    let f = DamperForce {
                        fx: lanes.fx[l],
                        fy: lanes.fy[l],
                        wall_contact: lanes.wall_contact[l],
                    };
                    each(i, f);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn damper() -> SqueezeFilmDamper {
        SqueezeFilmDamper {
            coeff: 6.762e-3 * 0.119 * 0.018_f64.powi(3) / 0.2e-3_f64.powi(3),
            clearance: 0.2e-3,
            eps_limit: 0.95,
            wall_stiffness: 1e9,
        }
    }

    #[test]
    fn circular_orbit_matches_closed_form() {
        let d = damper();
        let (mu, r, l, cl) = (6.762e-3, 0.119, 0.018_f64, 0.2e-3_f64);
        let omega = 400.0;
        for eps in [0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95] {
            let e = eps * cl;
            // journal at angle 0.7 on a circle, velocity tangential (+ψ).
            let (ps, pc) = 0.7_f64.sin_cos();
            let f = d.force(
                e * pc,
                e * ps,
                -e * omega * ps,
                e * omega * pc,
                d.nominal_wall(),
            );
            let fr = f.fx * pc + f.fy * ps;
            let ft = -f.fx * ps + f.fy * pc;
            let one = 1.0 - eps * eps;
            let fr_exact = -mu * r * l.powi(3) * omega * 2.0 * eps * eps / (cl * cl * one * one);
            let ft_exact = -mu * r * l.powi(3) * omega * PI * eps / (2.0 * cl * cl * one.powf(1.5));
            assert!(
                (fr - fr_exact).abs() <= 1e-6 * fr_exact.abs(),
                "ε={eps}: {fr} vs {fr_exact}"
            );
            assert!(
                (ft - ft_exact).abs() <= 1e-6 * ft_exact.abs(),
                "ε={eps}: {ft} vs {ft_exact}"
            );
        }
    }

    #[test]
    fn pure_squeeze_has_no_tangential_force_and_opposes_motion() {
        let d = damper();
        for (eps, v) in [(0.2, 0.01), (0.6, -0.02), (0.9, 0.005)] {
            let e = eps * d.clearance;
            let f = d.force(0.0, e, 0.0, v, d.nominal_wall()); // journal on +y, moving radially
            assert!(f.fx.abs() < 1e-12 * f.fy.abs());
            assert!(f.fy * v < 0.0);
        }
    }

    #[test]
    fn half_film_integrals_equal_the_general_form() {
        // The angle-free half-turn form against `film_integrals` over
        // [θ1, θ1 + π], for ε up to the limit and every start angle.
        for k in 0..=40 {
            let eps = 0.95 * f64::from(k) / 40.0;
            for j in 0..64 {
                let theta1 = -PI + 2.0 * PI * f64::from(j) / 64.0 + 0.01;
                let general = film_integrals(eps, theta1, theta1 + PI);
                let fast = half_film_integrals(eps, theta1.cos(), theta1.sin());
                let scale = general.i20.abs().max(general.i02.abs());
                for (a, b) in [
                    (fast.i20, general.i20),
                    (fast.i11, general.i11),
                    (fast.i02, general.i02),
                ] {
                    assert!(
                        (a - b).abs() <= 1e-12 * scale,
                        "ε={eps} θ1={theta1}: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn fixed_frame_force_equals_the_polar_form() {
        // `force` (no polar coordinates) against the polar force Fr, Ft of
        // PHYSICS.md §4 turned by ψ, with ε held at the limit and the wall
        // spring beyond it, over offsets, directions and velocities.
        let d = damper();
        for k in 0..=24 {
            let eps = 1.2 * f64::from(k) / 24.0 + 0.003;
            let e = eps * d.clearance;
            for j in 0..16 {
                let psi = -PI + 2.0 * PI * f64::from(j) / 16.0 + 0.1;
                let (sp, cp) = psi.sin_cos();
                for (e_dot, e_psi_dot) in [(0.02, 0.0), (-0.01, 0.03), (0.0, -0.04), (0.5, 0.2)] {
                    let (vx, vy) = (e_dot * cp - e_psi_dot * sp, e_dot * sp + e_psi_dot * cp);
                    let f = d.force(e * cp, e * sp, vx, vy, d.nominal_wall());
                    let (mut fr, ft) = polar_film_force(d.coeff, eps.min(0.95), e_dot, e_psi_dot);
                    if e > d.nominal_wall() {
                        fr -= d.wall_stiffness * (e - d.nominal_wall());
                    }
                    let (ex, ey) = (fr * cp - ft * sp, fr * sp + ft * cp);
                    let scale = ex.hypot(ey);
                    assert!(
                        (f.fx - ex).hypot(f.fy - ey) <= 1e-12 * scale,
                        "ε={eps} ψ={psi}: ({}, {}) vs ({ex}, {ey})",
                        f.fx,
                        f.fy
                    );
                    assert_eq!(f.wall_contact, e > d.nominal_wall());
                }
            }
        }
    }

    #[test]
    fn centred_journal_is_an_isotropic_viscous_damper() {
        // ε = 0: −(π/2)·μRL³/cl³·v (PHYSICS.md §4), for any direction of v,
        // at the centre and a hair off it.
        let d = damper();
        for (x, y) in [(0.0, 0.0), (1e-18, -2e-18), (3e-13, 0.0)] {
            for (vx, vy) in [(0.01, 0.0), (-0.003, 0.02), (0.0, -0.5)] {
                let f = d.force(x, y, vx, vy, d.nominal_wall());
                let (ex, ey) = (-0.5 * PI * d.coeff * vx, -0.5 * PI * d.coeff * vy);
                let scale = ex.hypot(ey);
                assert!(
                    (f.fx - ex).hypot(f.fy - ey) <= 1e-6 * scale,
                    "({x:e}, {y:e}) v ({vx}, {vy}): {f:?} vs ({ex}, {ey})"
                );
            }
        }
    }

    #[test]
    fn force_stays_finite_at_and_past_the_wall() {
        let d = damper();
        for eps in [0.95, 0.999, 1.0, 1.5, 10.0] {
            let e = eps * d.clearance;
            let f = d.force(e, 0.0, 0.3, -0.2, d.nominal_wall());
            assert!(f.fx.is_finite() && f.fy.is_finite());
            assert_eq!(f.wall_contact, eps > 0.95);
        }
    }
    #[test]
    fn atan_of_ratio_matches_libm() {
        // atan(n/d) for d > 0 over all three of its ranges and their joins
        // (|n/d| up to 10⁶), against libm's atan of the quotient, which is
        // itself within an ulp or so of the true value.
        let mut worst = 0.0_f64;
        for k in -20_000..=20_000 {
            let ratio = f64::from(k) * 5e-4;
            for d in [0.2, 0.31, 0.7, 1.0] {
                let (fast, libm) = (atan_of_ratio(ratio * d, d), (ratio * d / d).atan());
                if libm != 0.0 {
                    worst = worst.max(((fast - libm) / libm).abs());
                } else {
                    assert_eq!(fast, 0.0);
                }
            }
        }
        for k in 0..=2000 {
            let ratio = 10_f64.powf(-12.0 + 18.0 * f64::from(k) / 2000.0);
            for r in [ratio, -ratio] {
                let (fast, libm) = (atan_of_ratio(r, 1.0), r.atan());
                worst = worst.max(((fast - libm) / libm).abs());
            }
        }
        println!("atan_of_ratio: worst relative difference from libm {worst:.2e}");
        assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
    }
}
