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
use std::f64::consts::PI;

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
    /// [`half_film_integrals`] from the products. With w = 1/(1 + ε cos θ)
    /// at the ends (cos θ = ±cos θ1, from one division): sin 2χ =
    /// 2√(1−ε²)·w²·(sin θ cos θ + ε sin θ), and sin χ2 − sin χ1 =
    /// −√(1−ε²)·sin θ1·(w1 + w2).
    #[inline(always)]
    fn integrals(self) -> FilmIntegrals {
        let HalfTurn {
            eps_sq,
            root,
            eps_cos1,
            eps_sin1,
            cos1_sq,
            sin_cos1,
        } = self;
        let inv_root = 1.0 / root;
        let delta_chi = PI + 2.0 * atan(eps_sin1 * inv_root);
        let (near, far) = (1.0 + eps_cos1, 1.0 - eps_cos1);
        let inv_product = 1.0 / (near * far);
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
    /// stays finite for any state, and the contact is reported. Always
    /// inlined: the step loop compiles it for its vector unit
    /// ([`crate::wide`]).
    #[inline(always)]
    pub fn force(&self, x: f64, y: f64, vx: f64, vy: f64, wall: f64) -> DamperForce {
        let e_sq = x * x + y * y;
        let wall_contact = e_sq > wall * wall;
        let (mut fx, mut fy) = self.film_force(x, y, vx, vy, e_sq);
        if wall_contact {
            let e = e_sq.sqrt();
            let push = -self.wall_stiffness * (e - wall) / e;
            fx += push * x;
            fy += push * y;
        }
        DamperForce {
            fx,
            fy,
            wall_contact,
        }
    }

    /// The film's part of [`Self::force`], in the fixed frame without the
    /// journal's polar coordinates: with s = x·vx + y·vy = e·ė and
    /// c = x·vy − y·vx = e·eψ̇, the polar force Fr·u + Ft·u⊥ (u = (x, y)/e)
    /// is −(μRL³/cl³)/e²·[(I02·s + I11·c)·(x, y) + (I11·s + I20·c)·(−y, x)],
    /// and the half turn's products are ε·(cos θ1, sin θ1) = (−c, s)·(ε/e)/|v|
    /// and (cos² θ1, sin θ1 cos θ1) = (c², −s·c)/(e²·|v|²): no square root
    /// of e² and no division waiting on one (1/e², 1/|v| and √(1 − ε²)
    /// start together).
    #[inline(always)]
    fn film_force(&self, x: f64, y: f64, vx: f64, vy: f64, e_sq: f64) -> (f64, f64) {
        // √(a² + b²), not `hypot`: speeds and offsets are far from over-
        // and underflow, and libm's `hypot` costs several times more.
        let speed_sq = vx * vx + vy * vy;
        if speed_sq == 0.0 {
            return (0.0, 0.0);
        }
        // Centred journal: any direction gives the same (isotropic) film;
        // (x, y) taken a millionth of a micron out along x.
        let centre = 1e-12 * self.clearance;
        let (x, y, e_sq) = if e_sq > centre * centre {
            (x, y, e_sq)
        } else {
            (centre, 0.0, centre * centre)
        };
        let inv_clearance = 1.0 / self.clearance;
        let limit_sq = self.eps_limit * self.eps_limit;
        let eps_sq = e_sq * (inv_clearance * inv_clearance);
        // ε/e: 1/cl, or ε_lim/e where ε is held at the limit.
        let (eps_sq, eps_per_e) = if eps_sq > limit_sq {
            (limit_sq, self.held_eps_per_e(e_sq))
        } else {
            (eps_sq, inv_clearance)
        };
        let inv_speed = 1.0 / speed_sq.sqrt();
        let inv_e_sq = 1.0 / e_sq;
        let (s, c) = (x * vx + y * vy, x * vy - y * vx);
        let eps_over_speed = eps_per_e * inv_speed;
        let trig = inv_e_sq * (inv_speed * inv_speed);
        let i = HalfTurn {
            eps_sq,
            root: (1.0 - eps_sq).sqrt(),
            eps_cos1: -c * eps_over_speed,
            eps_sin1: s * eps_over_speed,
            cos1_sq: c * c * trig,
            sin_cos1: -(s * c) * trig,
        }
        .integrals();
        let radial = i.i02 * s + i.i11 * c;
        let tangential = i.i11 * s + i.i20 * c;
        let scale = -self.coeff * inv_e_sq;
        (
            scale * (radial * x - tangential * y),
            scale * (radial * y + tangential * x),
        )
    }

    /// ε_lim/e beyond the limit: out of line, so that the common case is a
    /// branch that does not wait for this root and division (as a select
    /// it would).
    #[cold]
    #[inline(never)]
    fn held_eps_per_e(&self, e_sq: f64) -> f64 {
        self.eps_limit / e_sq.sqrt()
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
}
