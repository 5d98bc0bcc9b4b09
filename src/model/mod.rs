//! The 8-DOF dual-rotor model (MODEL.md §1–§2): two rigid rotors on linear
//! supports, joined by the inter-shaft bearing, with optional squeeze film
//! dampers, mass unbalance and gravity.
//!
//! Every force acts at a point of a shaft; its generalised forces are its
//! virtual work at that point ([`ShaftPoint::generalised`]), which is what
//! keeps the linear part passive.

pub mod bearing;
pub mod damper;
pub mod drive;
pub mod frequencies;
pub mod linear;

use crate::config::RigConfig;
use bearing::{BearingForce, DefectProfile, InterShaftBearing};
use damper::{DamperForce, SqueezeFilmDamper};
use drive::DriveState;

/// Number of generalised coordinates.
pub const DOF: usize = 8;
/// Size of the state [q, q̇].
pub const STATE_LEN: usize = 2 * DOF;
/// The state s = [q, q̇].
pub type State = [f64; STATE_LEN];

/// Indices into q (MODEL.md §1).
pub mod coord {
    /// LP disc x.
    pub const X1: usize = 0;
    /// LP disc y.
    pub const Y1: usize = 1;
    /// LP tilt about x.
    pub const THETA_X: usize = 2;
    /// LP tilt about y.
    pub const THETA_Y: usize = 3;
    /// HP disc x.
    pub const X2: usize = 4;
    /// HP disc y.
    pub const Y2: usize = 5;
    /// HP tilt about x.
    pub const PHI_X: usize = 6;
    /// HP tilt about y.
    pub const PHI_Y: usize = 7;
    /// Names, for CSV headers and channel lists.
    pub const NAMES: [&str; 8] = [
        "x1", "y1", "theta_x", "theta_y", "x2", "y2", "phi_x", "phi_y",
    ];
}

/// Which rotor a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rotor {
    /// Low pressure (inner shaft).
    Lp,
    /// High pressure (outer shaft).
    Hp,
}

impl Rotor {
    /// Index of the rotor's first coordinate in q.
    const fn base(self) -> usize {
        match self {
            Rotor::Lp => 0,
            Rotor::Hp => 4,
        }
    }
}

/// A point on a shaft at signed axial position `a` from its disc centre:
/// x = x_disc + a·tilt_y, y = y_disc − a·tilt_x (MODEL.md §1 table, with
/// a = l1, −l2, l3, −l5 and −l4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftPoint {
    /// The rotor.
    pub rotor: Rotor,
    /// Signed axial position, m.
    pub axial: f64,
}

impl ShaftPoint {
    /// (x, y) of the point for coordinates (or velocities, or accelerations) `q`.
    #[inline]
    pub fn of(&self, q: &[f64]) -> (f64, f64) {
        let b = self.rotor.base();
        (
            q[b] + self.axial * q[b + 3],
            q[b + 1] - self.axial * q[b + 2],
        )
    }

    /// Add the generalised forces of a force (fx, fy) applied at the point
    /// to `gen`: its virtual work δW = fx·δx_p + fy·δy_p.
    #[inline]
    pub fn generalised(&self, fx: f64, fy: f64, gen: &mut [f64; DOF]) {
        let b = self.rotor.base();
        gen[b] += fx;
        gen[b + 1] += fy;
        gen[b + 2] -= self.axial * fy;
        gen[b + 3] += self.axial * fx;
    }
}

/// A linear spring and damper from a shaft point to ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Where it holds the shaft.
    pub point: ShaftPoint,
    /// Stiffness, N/m.
    pub stiffness: f64,
    /// Damping, N·s/m.
    pub damping: f64,
}

/// Every force of one evaluation, for output and sensors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forces {
    /// Inter-shaft bearing force on the HP rotor.
    pub bearing: BearingForce,
    /// Film force of each damper on its journal (zero when off).
    pub dampers: [DamperForce; 3],
}

/// The rig's equations of motion, with everything derived from the
/// configuration once.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    /// The configuration it was built from (dampers' `enabled` kept in sync).
    pub config: RigConfig,
    /// Diagonal of M: m1, m1, Jd1, Jd1, m2, m2, Jd2, Jd2.
    pub mass: [f64; DOF],
    /// 1 / each entry of `mass` (multiplying is cheaper than dividing).
    pub inv_mass: [f64; DOF],
    /// Polar inertias Jp1, Jp2.
    pub polar: [f64; 2],
    /// Supports 1 (LP front), 2 (LP rear), 3 (HP front).
    pub supports: [Support; 3],
    /// The bearing's point on the LP rotor (inner ring).
    pub bearing_lp: ShaftPoint,
    /// The bearing's point on the HP rotor (outer ring).
    pub bearing_hp: ShaftPoint,
    /// The inter-shaft bearing.
    pub bearing: InterShaftBearing,
    /// Dampers at supports 1, 2, 3; `None` when switched off.
    pub dampers: [Option<SqueezeFilmDamper>; 3],
    /// m_j·e_j of the LP and HP rotors, kg·m.
    pub unbalance: [f64; 2],
    /// g, m/s².
    pub gravity: f64,
}

impl Rig {
    /// Build the model from a validated configuration.
    pub fn new(config: &RigConfig) -> Self {
        let (r, g, s) = (&config.rotors, &config.geometry, &config.supports);
        let point = |rotor, axial| ShaftPoint { rotor, axial };
        let support = |p, sp: &crate::config::SupportParams| Support {
            point: p,
            stiffness: sp.stiffness,
            damping: sp.damping,
        };
        let mass = [
            r.lp.mass,
            r.lp.mass,
            r.lp.diametral_inertia,
            r.lp.diametral_inertia,
            r.hp.mass,
            r.hp.mass,
            r.hp.diametral_inertia,
            r.hp.diametral_inertia,
        ];
        let mut rig = Self {
            config: config.clone(),
            mass,
            inv_mass: mass.map(|m| 1.0 / m),
            polar: [r.lp.polar_inertia, r.hp.polar_inertia],
            supports: [
                support(point(Rotor::Lp, g.l1), &s.lp_front),
                support(point(Rotor::Lp, -g.l2), &s.lp_rear),
                support(point(Rotor::Hp, g.l3), &s.hp_front),
            ],
            bearing_lp: point(Rotor::Lp, -g.l5),
            bearing_hp: point(Rotor::Hp, -g.l4),
            bearing: InterShaftBearing::new(&config.bearing, &config.defect),
            dampers: [None; 3],
            unbalance: [
                r.lp.mass * config.unbalance.lp_eccentricity,
                r.hp.mass * config.unbalance.hp_eccentricity,
            ],
            gravity: config.gravity,
        };
        for i in 0..3 {
            let on = config.dampers.by_support()[i].enabled;
            rig.set_damper(i, on);
        }
        rig
    }

    /// Switch the damper at support `index` (0, 1, 2) on or off.
    pub fn set_damper(&mut self, index: usize, on: bool) {
        let Some(params) = self.config.dampers.by_support_mut().into_iter().nth(index) else {
            return;
        };
        params.enabled = on;
        let params = *params;
        self.dampers[index] =
            on.then(|| SqueezeFilmDamper::new(&params, &self.config.dampers.wall));
    }

    /// Insert, change or remove the inner-ring defect; it acts from the next
    /// evaluation on. `config.defect` is kept in sync (its length is
    /// span·ri). A profile without depth or span counts as no defect, as in
    /// [`DefectProfile::from_params`].
    pub fn set_defect(&mut self, defect: Option<DefectProfile>) {
        let defect = defect.filter(|d| d.depth > 0.0 && d.span > 0.0);
        self.bearing.defect = defect;
        let params = &mut self.config.defect;
        params.present = defect.is_some();
        if let Some(d) = defect {
            params.depth = d.depth;
            params.length = d.span * self.config.bearing.inner_radius;
            params.initial_angle = d.initial_angle;
        }
    }

    /// Which dampers are on, in support order.
    pub fn dampers_on(&self) -> [bool; 3] {
        [0, 1, 2].map(|i| self.dampers[i].is_some())
    }

    /// Relative displacement (dx, dy) of the rings: LP (inner) minus HP (outer).
    #[inline]
    pub fn bearing_offset(&self, q: &[f64]) -> (f64, f64) {
        let (xl, yl) = self.bearing_lp.of(q);
        let (xh, yh) = self.bearing_hp.of(q);
        (xl - xh, yl - yh)
    }

    /// Accelerations q̈ for state `s` and rotor kinematics `drive`, with the
    /// forces that produced them. Allocates nothing.
    #[inline]
    pub fn accelerations(&self, s: &State, drive: &DriveState) -> ([f64; DOF], Forces) {
        let (q, v) = s.split_at(DOF);
        let mut gen = [0.0; DOF];
        let mut forces = Forces::default();

        for (i, sup) in self.supports.iter().enumerate() {
            let (x, y) = sup.point.of(q);
            let (vx, vy) = sup.point.of(v);
            let mut fx = -sup.stiffness * x - sup.damping * vx;
            let mut fy = -sup.stiffness * y - sup.damping * vy;
            if let Some(sfd) = &self.dampers[i] {
                let f = sfd.force(x, y, vx, vy);
                fx += f.fx;
                fy += f.fy;
                forces.dampers[i] = f;
            }
            sup.point.generalised(fx, fy, &mut gen);
        }

        let (dx, dy) = self.bearing_offset(q);
        let fb = self.bearing.force(dx, dy, drive.lp.angle, drive.hp.angle);
        self.bearing_hp.generalised(fb.fx, fb.fy, &mut gen);
        self.bearing_lp.generalised(-fb.fx, -fb.fy, &mut gen);
        forces.bearing = fb;

        // Unbalance and gravity act at the disc centres.
        for (j, k) in [drive.lp, drive.hp].iter().enumerate() {
            let b = 4 * j;
            let (sa, ca) = k.angle.sin_cos();
            let w2 = k.speed * k.speed;
            gen[b] += self.unbalance[j] * (w2 * ca + k.accel * sa);
            gen[b + 1] +=
                self.unbalance[j] * (w2 * sa - k.accel * ca) - self.mass[b] * self.gravity;
        }

        // Gyroscopic moments: Jd·θ̈x = −Jp·ω·θ̇y …, Jd·θ̈y = +Jp·ω·θ̇x.
        for (j, w) in [drive.lp.speed, drive.hp.speed].iter().enumerate() {
            let b = 4 * j;
            let h = self.polar[j] * w;
            gen[b + 2] -= h * v[b + 3];
            gen[b + 3] += h * v[b + 2];
        }

        let mut acc = [0.0; DOF];
        for i in 0..DOF {
            acc[i] = gen[i] * self.inv_mass[i];
        }
        (acc, forces)
    }

    /// ds/dt = [q̇, q̈].
    #[inline]
    pub fn derivatives(&self, s: &State, drive: &DriveState, ds: &mut State) {
        let (acc, _) = self.accelerations(s, drive);
        ds[..DOF].copy_from_slice(&s[DOF..]);
        ds[DOF..].copy_from_slice(&acc);
    }

    /// Kinetic energy ½q̇ᵀMq̇ plus the elastic energy of supports and bearing
    /// at fixed rotor angles (J): the energy the unforced system must not gain.
    pub fn mechanical_energy(&self, s: &State, drive: &DriveState) -> f64 {
        let (q, v) = s.split_at(DOF);
        let kinetic: f64 = (0..DOF).map(|i| 0.5 * self.mass[i] * v[i] * v[i]).sum();
        let springs: f64 = self
            .supports
            .iter()
            .map(|sup| {
                let (x, y) = sup.point.of(q);
                0.5 * sup.stiffness * (x * x + y * y)
            })
            .sum();
        let (dx, dy) = self.bearing_offset(q);
        let rollers = self
            .bearing
            .potential_energy(dx, dy, drive.lp.angle, drive.hp.angle);
        kinetic + springs + rollers
    }
}
