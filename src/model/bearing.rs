//! The inter-shaft cylindrical roller bearing with a local defect on its
//! inner ring (MODEL.md §3).

use crate::config::{BearingParams, DefectParams};
use std::f64::consts::TAU;

/// The trapezoidal groove on the inner ring: flat bottom over the middle
/// 80 % of its span, linear ramps over 10 % at each end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefectProfile {
    /// Depth δe, m.
    pub depth: f64,
    /// Angular span Δ = le/ri, rad.
    pub span: f64,
    /// Initial angle φe of the leading edge, rad.
    pub initial_angle: f64,
}

impl DefectProfile {
    /// The defect of a configuration, if it is present and has depth and length.
    pub fn from_params(p: &DefectParams, inner_radius: f64) -> Option<Self> {
        (p.present && p.depth > 0.0 && p.length > 0.0).then(|| Self {
            depth: p.depth,
            span: p.length / inner_radius,
            initial_angle: p.initial_angle,
        })
    }

    /// Depth under a roller at angle `psi` ∈ [0, 2π) past the leading edge.
    #[inline]
    pub fn depth_at(&self, psi: f64) -> f64 {
        let ramp = 0.1 * self.span;
        if psi > self.span || psi < 0.0 {
            0.0
        } else if psi < ramp {
            self.depth * psi / ramp
        } else if psi <= self.span - ramp {
            self.depth
        } else {
            self.depth * (self.span - psi) / ramp
        }
    }
}

/// Force of the bearing on the HP rotor (the LP rotor gets its negative).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BearingForce {
    /// x component, N.
    pub fx: f64,
    /// y component, N.
    pub fy: f64,
    /// Rollers in contact.
    pub rollers_loaded: u32,
}

/// The bearing with its rollers' fixed angular offsets precomputed, so a force
/// evaluation costs one sin/cos pair plus one power per loaded roller.
#[derive(Debug, Clone, PartialEq)]
pub struct InterShaftBearing {
    /// Contact stiffness Kb.
    pub stiffness: f64,
    /// Contact exponent n.
    pub exponent: f64,
    /// Radial clearance δ0.
    pub clearance: f64,
    /// Inner race radius ri.
    pub inner_radius: f64,
    /// Outer race radius ro.
    pub outer_radius: f64,
    /// The inner-ring defect, if any.
    pub defect: Option<DefectProfile>,
    /// 2π(k − 1)/Nb and its cosine and sine, k = 1…Nb.
    offsets: Vec<(f64, f64, f64)>,
}

impl InterShaftBearing {
    /// From the configuration.
    pub fn new(b: &BearingParams, d: &DefectParams) -> Self {
        let n = b.rollers as usize;
        let offsets = (0..n)
            .map(|k| {
                let a = TAU * k as f64 / n as f64;
                (a, a.cos(), a.sin())
            })
            .collect();
        Self {
            stiffness: b.contact_stiffness,
            exponent: b.exponent,
            clearance: b.clearance,
            inner_radius: b.inner_radius,
            outer_radius: b.outer_radius,
            defect: DefectProfile::from_params(d, b.inner_radius),
            offsets,
        }
    }

    /// Number of rollers.
    pub fn rollers(&self) -> usize {
        self.offsets.len()
    }

    /// Cage angle θc = (ri·φ1 + ro·φ2)/(ri + ro), rollers rolling without slip.
    #[inline]
    pub fn cage_angle(&self, lp_angle: f64, hp_angle: f64) -> f64 {
        (self.inner_radius * lp_angle + self.outer_radius * hp_angle)
            / (self.inner_radius + self.outer_radius)
    }

    /// Calls `visit(cos γk, sin γk, δk)` for every roller that may be in
    /// contact, where δk is its deformation (the visitor checks δk > 0).
    /// `dx`, `dy`: inner ring (LP) minus outer ring (HP) at the bearing.
    ///
    /// A roller touches only if its healthy deformation dx·cos γ + dy·sin γ − δ0
    /// is positive (the defect only deepens the gap), and those rollers form
    /// one arc centred on the direction of (dx, dy). So the walk starts at the
    /// roller nearest that direction and goes each way until the healthy
    /// deformation turns negative: a few of preset `sfd`'s 34 rollers instead
    /// of all of them.
    #[inline]
    fn for_each_roller(
        &self,
        dx: f64,
        dy: f64,
        lp_angle: f64,
        hp_angle: f64,
        mut visit: impl FnMut(f64, f64, f64),
    ) {
        if dx * dx + dy * dy <= self.clearance * self.clearance {
            return;
        }
        let n = self.offsets.len();
        let cage = self.cage_angle(lp_angle, hp_angle);
        let (sc, cc) = cage.sin_cos();
        // ψk = (γk − θe) mod 2π = (offset_k + (θc − θe)) mod 2π.
        let defect_phase = self
            .defect
            .map(|d| (cage - (lp_angle + d.initial_angle)).rem_euclid(TAU));
        // Visits roller k if it is loaded when healthy; returns whether it was.
        let mut try_roller = |k: usize| {
            let (offset, co, so) = self.offsets[k];
            let cos_g = co * cc - so * sc;
            let sin_g = so * cc + co * sc;
            let healthy = dx * cos_g + dy * sin_g - self.clearance;
            if healthy <= 0.0 {
                return false;
            }
            let mut delta = healthy;
            if let (Some(d), Some(phase)) = (&self.defect, defect_phase) {
                let mut psi = offset + phase;
                if psi >= TAU {
                    psi -= TAU;
                }
                delta -= d.depth_at(psi);
            }
            visit(cos_g, sin_g, delta);
            true
        };
        let pitch = TAU / n as f64;
        let nearest =
            (((dy.atan2(dx) - cage) / pitch).round() as i64).rem_euclid(n as i64) as usize;
        if !try_roller(nearest) {
            return;
        }
        let mut forward = 1;
        while forward < n && try_roller((nearest + forward) % n) {
            forward += 1;
        }
        let mut backward = 1;
        while backward + forward < n + 1 && try_roller((nearest + n - backward) % n) {
            backward += 1;
        }
    }

    /// Fb = Kb·Σ [δk]₊ⁿ (cos γk, sin γk), the force on the HP rotor.
    #[inline]
    pub fn force(&self, dx: f64, dy: f64, lp_angle: f64, hp_angle: f64) -> BearingForce {
        let mut f = BearingForce::default();
        self.for_each_roller(dx, dy, lp_angle, hp_angle, |c, s, delta| {
            if delta > 0.0 {
                let p = delta.powf(self.exponent);
                f.fx += p * c;
                f.fy += p * s;
                f.rollers_loaded += 1;
            }
        });
        f.fx *= self.stiffness;
        f.fy *= self.stiffness;
        f
    }

    /// Elastic energy stored in the rollers, Kb/(n+1)·Σ [δk]₊ⁿ⁺¹ (J): the
    /// potential of [`Self::force`] at fixed angles.
    pub fn potential_energy(&self, dx: f64, dy: f64, lp_angle: f64, hp_angle: f64) -> f64 {
        let mut e = 0.0;
        self.for_each_roller(dx, dy, lp_angle, hp_angle, |_, _, delta| {
            if delta > 0.0 {
                e += delta.powf(self.exponent + 1.0);
            }
        });
        self.stiffness / (self.exponent + 1.0) * e
    }

    /// The 2×2 stiffness ∂Fb/∂(dx, dy) at fixed angles, [[kxx, kxy], [kyx, kyy]]
    /// (for linearised modes).
    pub fn stiffness_matrix(
        &self,
        dx: f64,
        dy: f64,
        lp_angle: f64,
        hp_angle: f64,
    ) -> [[f64; 2]; 2] {
        let mut k = [[0.0; 2]; 2];
        self.for_each_roller(dx, dy, lp_angle, hp_angle, |c, s, delta| {
            if delta > 0.0 {
                let slope = self.stiffness * self.exponent * delta.powf(self.exponent - 1.0);
                k[0][0] += slope * c * c;
                k[0][1] += slope * c * s;
                k[1][0] += slope * s * c;
                k[1][1] += slope * s * s;
            }
        });
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RigConfig;

    fn profile() -> DefectProfile {
        DefectProfile {
            depth: 20e-6,
            span: 1.0,
            initial_angle: 0.0,
        }
    }

    #[test]
    fn defect_depth_at_corners_and_ramps() {
        let d = profile();
        assert_eq!(d.depth_at(0.0), 0.0);
        assert!((d.depth_at(0.05) - 10e-6).abs() < 1e-18); // half way up the leading ramp
        assert!((d.depth_at(0.1) - 20e-6).abs() < 1e-18); // corner
        assert_eq!(d.depth_at(0.5), 20e-6);
        assert_eq!(d.depth_at(0.9), 20e-6); // corner
        assert!((d.depth_at(0.95) - 10e-6).abs() < 1e-18);
        assert!(d.depth_at(1.0).abs() < 1e-18);
        assert_eq!(d.depth_at(1.0001), 0.0);
        assert_eq!(d.depth_at(3.0), 0.0);
    }

    #[test]
    fn defect_span_is_length_over_inner_radius() {
        let cfg = RigConfig::preset("defect", &[]).unwrap();
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        let d = b.defect.unwrap();
        assert!((d.span - 10e-3 / 0.058).abs() < 1e-15);
    }

    #[test]
    fn force_is_minus_gradient_of_potential() {
        let cfg = RigConfig::preset("sfd", &[]).unwrap();
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        let (dx, dy, a1, a2) = (12e-6, -41e-6, 0.3, 1.7);
        let h = 1e-10;
        let gx = (b.potential_energy(dx + h, dy, a1, a2) - b.potential_energy(dx - h, dy, a1, a2))
            / (2.0 * h);
        let gy = (b.potential_energy(dx, dy + h, a1, a2) - b.potential_energy(dx, dy - h, a1, a2))
            / (2.0 * h);
        let f = b.force(dx, dy, a1, a2);
        // dU/d(dx) is the force on the inner ring's displacement, i.e. on HP.
        assert!(
            (f.fx - gx).abs() < 1e-6 * f.fx.abs().max(1.0),
            "{} {}",
            f.fx,
            gx
        );
        assert!(
            (f.fy - gy).abs() < 1e-6 * f.fy.abs().max(1.0),
            "{} {}",
            f.fy,
            gy
        );
        assert!(f.rollers_loaded > 0);
    }

    #[test]
    fn single_roller_line_contact_closed_form() {
        // A displacement along one roller's direction loads it, and only it
        // when the others point away: F = Kb·(d − δ0)ⁿ.
        let mut cfg = RigConfig::preset("defect", &[]).unwrap();
        cfg.bearing.rollers = 3;
        cfg.defect.present = false;
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        let d = 5e-6;
        let f = b.force(d, 0.0, 0.0, 0.0);
        let expected = 1.0e8 * (d - 1e-6_f64).powf(10.0 / 9.0);
        assert_eq!(f.rollers_loaded, 1);
        assert!((f.fx - expected).abs() < 1e-12 * expected);
        assert!(f.fy.abs() < 1e-12 * expected);
    }

    #[test]
    fn visiting_only_the_contact_window_misses_no_roller() {
        // Brute force over every roller, as MODEL.md §3 writes the sum.
        let cfg = RigConfig::preset("sfd", &[]).unwrap();
        let mut defect = cfg.defect;
        defect.present = true;
        let b = InterShaftBearing::new(&cfg.bearing, &defect);
        let nb = cfg.bearing.rollers as usize;
        let mut seed = 12345u64;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let (e, psi) = (80e-6 * uniform(), TAU * uniform());
            let (dx, dy) = (e * psi.cos(), e * psi.sin());
            let (a1, a2) = (100.0 * uniform(), 100.0 * uniform());
            let theta_c = b.cage_angle(a1, a2);
            let d = b.defect.unwrap();
            let (mut fx, mut fy) = (0.0, 0.0);
            for k in 0..nb {
                let g = TAU * k as f64 / nb as f64 + theta_c;
                let psi_k = (g - (a1 + d.initial_angle)).rem_euclid(TAU);
                let delta = dx * g.cos() + dy * g.sin() - b.clearance - d.depth_at(psi_k);
                if delta > 0.0 {
                    fx += b.stiffness * delta.powf(b.exponent) * g.cos();
                    fy += b.stiffness * delta.powf(b.exponent) * g.sin();
                }
            }
            let f = b.force(dx, dy, a1, a2);
            let scale = 1e-9 * (fx.hypot(fy)).max(1e-3);
            assert!(
                (f.fx - fx).abs() < scale && (f.fy - fy).abs() < scale,
                "{f:?} vs {fx} {fy}"
            );
        }
    }

    #[test]
    fn defect_under_a_roller_unloads_it() {
        let mut cfg = RigConfig::preset("defect", &[]).unwrap();
        cfg.bearing.rollers = 1;
        cfg.defect.initial_angle = -0.05; // roller at γ = 0 sits 0.05 rad into the groove
        let b = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        let d = 15e-6; // less than δ0 + δe: the roller over the groove is free
        assert_eq!(b.force(d, 0.0, 0.0, 0.0).rollers_loaded, 0);
        cfg.defect.present = false;
        let healthy = InterShaftBearing::new(&cfg.bearing, &cfg.defect);
        assert_eq!(healthy.force(d, 0.0, 0.0, 0.0).rollers_loaded, 1);
    }
}
