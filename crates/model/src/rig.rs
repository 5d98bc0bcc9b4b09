//! The 8-DOF dual-rotor model (PHYSICS.md §1–§2): two rigid rotors on linear
//! supports, joined by the inter-shaft bearing, with optional squeeze film
//! dampers, mass unbalance and gravity.
//!
//! Every force acts at a point of a shaft; its generalised forces are its
//! virtual work at that point ([`ShaftPoint::generalised`]), which is what
//! keeps the linear part passive.

use crate::bearing::{BearingForce, CagePhase, DefectProfile, InterShaftBearing};
use crate::config::{DefectParams, RigConfig};
use crate::damper::{DamperBank, DamperForce, SqueezeFilmDamper};
use crate::drive::{DriveState, Kinematics};
use crate::fastmath::sincos::sin_cos_lanes;
use crate::fastmath::Phasor;
use crate::positions::PerSupport;

/// Number of generalised coordinates.
pub const DOF: usize = 8;
/// Size of the state [q, q̇].
pub const STATE_LEN: usize = 2 * DOF;
/// The state s = [q, q̇].
pub type State = [f64; STATE_LEN];

/// Indices into q (PHYSICS.md §1).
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rotor {
    /// Low pressure (inner shaft).
    #[default]
    Lp,
    /// High pressure (outer shaft).
    Hp,
}

impl Rotor {
    /// Index of the rotor's first coordinate in q.
    pub(crate) const fn base(self) -> usize {
        match self {
            Rotor::Lp => 0,
            Rotor::Hp => 4,
        }
    }
}

/// A point on a shaft at signed axial position `a` from its disc centre:
/// x = x_disc + a·tilt_y, y = y_disc − a·tilt_x (PHYSICS.md §1 table, with
/// a = l1, −l2, l3, −l5 and −l4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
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
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Support {
    /// Where it holds the shaft.
    pub point: ShaftPoint,
    /// Stiffness, N/m.
    pub stiffness: f64,
    /// Damping, N·s/m.
    pub damping: f64,
}

/// The supports of one rotor as generalised forces, Σk·aⁱ and Σc·aⁱ over
/// its supports at axial positions a, i = 0, 1, 2. A support's point moves
/// by x_p = x + a·θy, y_p = y − a·θx, and its force (fx, fy) does the
/// virtual work of fx on x and a·fx on θy, fy on y and −a·fy on θx; so
/// −k·(x_p, y_p) − c·(ẋ_p, ẏ_p) summed over the supports is four short
/// dot products with these sums.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct SupportMoments {
    /// Σk, Σk·a, Σk·a².
    stiffness: [f64; 3],
    /// Σc, Σc·a, Σc·a².
    damping: [f64; 3],
}

/// Both rotors' [`SupportMoments`] as lanes, one per generalised force
/// (x, y, θx, θy of LP, then of HP): generalised force i is
/// σi·(((Ai·pi + Bi·ti) + Ci·ṗi) + Di·ṫi), where per rotor (p, t) =
/// ((x, y, y, x), (θy, −θx, −θx, θy)), (A, B) = ((Σk, Σk, Σka, Σka),
/// (Σka, Σka, Σka², Σka²)), (C, D) the same of the damping, and σ =
/// (−1, −1, 1, −1): each rotor's four dot products as four lanes of
/// straight-line arithmetic (one AVX2 vector per operation, where the
/// pairs of the plain form compiled to scalar code with shuffles), the
/// same operations in the same order, so the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct SupportLanes {
    a: [f64; DOF],
    b: [f64; DOF],
    c: [f64; DOF],
    d: [f64; DOF],
    sign: [f64; DOF],
}

impl SupportLanes {
    fn new(rotors: &[SupportMoments; 2]) -> Self {
        let mut lanes = Self::default();
        for (r, m) in rotors.iter().enumerate() {
            let ([k0, k1, k2], [c0, c1, c2]) = (m.stiffness, m.damping);
            let base = 4 * r;
            lanes.a[base..base + 4].copy_from_slice(&[k0, k0, k1, k1]);
            lanes.b[base..base + 4].copy_from_slice(&[k1, k1, k2, k2]);
            lanes.c[base..base + 4].copy_from_slice(&[c0, c0, c1, c1]);
            lanes.d[base..base + 4].copy_from_slice(&[c1, c1, c2, c2]);
            lanes.sign[base..base + 4].copy_from_slice(&[-1.0, -1.0, 1.0, -1.0]);
        }
        lanes
    }

    /// The supports' generalised forces at coordinates `q` and velocities
    /// `v`.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // parallel lanes, one index
    fn generalised(&self, q: &[f64; DOF], v: &[f64; DOF]) -> [f64; DOF] {
        let mut gen = [0.0; DOF];
        for base in [0, 4] {
            // (x, y, y, x) and (θy, −θx, −θx, θy) of the rotor.
            let point = |x: &[f64; DOF]| [x[base], x[base + 1], x[base + 1], x[base]];
            let tilt = |x: &[f64; DOF]| [x[base + 3], -x[base + 2], -x[base + 2], x[base + 3]];
            let (p, t, pv, tv) = (point(q), tilt(q), point(v), tilt(v));
            let lanes =
                |c: &[f64; DOF]| -> [f64; 4] { [c[base], c[base + 1], c[base + 2], c[base + 3]] };
            let (a, b, c, d, sign) = (
                lanes(&self.a),
                lanes(&self.b),
                lanes(&self.c),
                lanes(&self.d),
                lanes(&self.sign),
            );
            for i in 0..4 {
                gen[base + i] = sign[i] * (a[i] * p[i] + b[i] * t[i] + c[i] * pv[i] + d[i] * tv[i]);
            }
        }
        gen
    }
}

/// Adds the generalised forces of (fx, fy) at signed axial position
/// `axial` on the rotor whose coordinates start at `BASE`: constant
/// indices keep `gen` in registers.
#[inline(always)]
fn add_point_force<const BASE: usize>(gen: &mut [f64; DOF], axial: f64, fx: f64, fy: f64) {
    gen[BASE] += fx;
    gen[BASE + 1] += fy;
    gen[BASE + 2] -= axial * fy;
    gen[BASE + 3] += axial * fx;
}

impl ShaftPoint {
    /// [`Self::generalised`] for the hot path (see [`add_point_force`]).
    #[inline(always)]
    fn add_force(&self, fx: f64, fy: f64, gen: &mut [f64; DOF]) {
        match self.rotor {
            Rotor::Lp => add_point_force::<0>(gen, self.axial, fx, fy),
            Rotor::Hp => add_point_force::<4>(gen, self.axial, fx, fy),
        }
    }
}

/// q and q̇ of state `s`, as arrays (no index checked where they are read).
#[inline(always)]
fn split_state(s: &State) -> (&[f64; DOF], &[f64; DOF]) {
    let (q, v) = s.split_at(DOF);
    (
        q.try_into().expect("q is the first half"),
        v.try_into().expect("q̇ is the second half"),
    )
}

/// Every force of one evaluation, for output and sensors.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Forces {
    /// Inter-shaft bearing force on the HP rotor.
    pub bearing: BearingForce,
    /// Film force of each damper on its journal (zero when off), in
    /// support order.
    pub dampers: PerSupport<DamperForce>,
}

/// What the equations of motion derive from the rotor kinematics alone at
/// one instant: the angles' trigonometry, the bearing's cage phase, the
/// unbalance and gravity forces, and the speeds. A stepper builds it once
/// per stage time ([`Rig::phases`], or [`Rig::phases_with`] from phasors
/// advanced by a rotation) for all evaluations there. (Under 128 bytes, so
/// copies of it stay inline moves.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivePhases {
    /// Rotor speeds ω1, ω2 (the gyroscopic moments), rad/s.
    speeds: [f64; 2],
    /// (cos φ1, sin φ1).
    pub lp: Phasor,
    /// (cos φ2, sin φ2).
    pub hp: Phasor,
    /// The cage: (cos θc, sin θc) and its angle past the defect.
    pub cage: CagePhase,
    /// Unbalance plus gravity on the discs: (x, y) of LP, then of HP, N.
    disc_forces: [f64; 4],
}

/// e^{iα} of three angles at once, inline and without libm
/// ([`sin_cos_lanes`]: within 2 ulp of `sin_cos`; one lane of padding).
#[inline(always)]
fn phasors_of(angles: [f64; 3]) -> [Phasor; 3] {
    let (sin, cos) = sin_cos_lanes(&[angles[0], angles[1], angles[2], 0.0]);
    [
        Phasor {
            cos: cos[0],
            sin: sin[0],
        },
        Phasor {
            cos: cos[1],
            sin: sin[1],
        },
        Phasor {
            cos: cos[2],
            sin: sin[2],
        },
    ]
}

#[cfg(test)]
impl DrivePhases {
    /// The unbalance and gravity forces, for the clock's tests.
    pub(crate) fn disc_forces_for_tests(&self) -> [f64; 4] {
        self.disc_forces
    }
}

/// The rig's equations of motion, with everything derived from the
/// configuration once. Nothing outside this crate changes a `Rig`: the
/// plant ([`crate::sim::Simulation`]) owns it, holds the damper switches
/// as its own state, and rebuilds what depends on a physical value that a
/// command changes (the defect).
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    /// The configuration it was built from, never changed: what commands
    /// change is held once, where it acts (the defect here, [`Rig::defect`];
    /// the damper switches and the speed program in the plant,
    /// [`crate::sim::Simulation::config_now`] gathers them).
    pub config: RigConfig,
    /// The bearing's first defect now, as configured or last commanded
    /// (the equations use its profile, `bearing.defect`).
    defect: DefectParams,
    /// Diagonal of M: m1, m1, Jd1, Jd1, m2, m2, Jd2, Jd2 (read-only,
    /// [`Rig::mass`]: `inv_mass` is taken from it).
    mass: [f64; DOF],
    /// 1 / each entry of `mass` (multiplying is cheaper than dividing).
    inv_mass: [f64; DOF],
    /// Polar inertias Jp1, Jp2.
    pub polar: [f64; 2],
    /// The supports, in support order (the positions of
    /// `config.supports`; 1 LP front, 2 LP rear, 3 HP front in the
    /// presets). The equations use their sums per rotor, taken once in
    /// [`Rig::new`] (so read-only: [`Rig::supports`]).
    supports: PerSupport<Support>,
    /// The bearing's point on the LP rotor (inner ring).
    pub bearing_lp: ShaftPoint,
    /// The bearing's point on the HP rotor (outer ring).
    pub bearing_hp: ShaftPoint,
    /// The inter-shaft bearing.
    pub bearing: InterShaftBearing,
    /// The damper at each support (each acts only while the plant has it
    /// switched on). The equations use `damper_bank`, built from these in
    /// [`Rig::new`] (so read-only: [`Rig::dampers`]).
    dampers: PerSupport<SqueezeFilmDamper>,
    /// m_j·e_j of the LP and HP rotors, kg·m.
    pub unbalance: [f64; 2],
    /// g, m/s².
    pub gravity: f64,
    /// The bearing surfaces' RMS roughness relative to new (1 new; a
    /// `Command::Roughness` changes it): it scales the healthy bearing's
    /// own broadband noise where a signal environment adds it
    /// (PHYSICS.md §3, "Run to failure"); the equations of motion do not
    /// see it.
    pub bearing_roughness: f64,
    /// The LP and HP rotors' supports summed once from `supports`.
    support_lanes: SupportLanes,
    /// `dampers` laid out to be computed side by side.
    damper_bank: DamperBank,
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
        let supports: PerSupport<Support> = s
            .iter()
            .map(|(p, sp)| {
                let axial = p.axial_from_geometry.map(|f| f(g)).or(sp.axial);
                support(point(p.rotor, axial.unwrap_or(0.0)), sp)
            })
            .collect();
        let mut support_moments = [SupportMoments::default(); 2];
        for sup in supports.iter() {
            let m = &mut support_moments[sup.point.rotor.base() / 4];
            let a = sup.point.axial;
            for (i, power) in [1.0, a, a * a].into_iter().enumerate() {
                m.stiffness[i] += sup.stiffness * power;
                m.damping[i] += sup.damping * power;
            }
        }
        let dampers: PerSupport<SqueezeFilmDamper> = config
            .dampers
            .by_support()
            .map(|p| SqueezeFilmDamper::new(p, &config.dampers.wall))
            .collect();
        let damper_bank = DamperBank::new(&dampers, &supports.map(|s| s.point));
        Self {
            config: config.clone(),
            defect: config.defect,
            mass,
            inv_mass: mass.map(|m| 1.0 / m),
            polar: [r.lp.polar_inertia, r.hp.polar_inertia],
            supports,
            bearing_lp: point(Rotor::Lp, -g.l5),
            bearing_hp: point(Rotor::Hp, -g.l4),
            bearing: InterShaftBearing::with_defects(
                &config.bearing,
                &config.defect,
                &config.defects,
            ),
            damper_bank,
            dampers,
            unbalance: [
                r.lp.mass * config.unbalance.lp_eccentricity,
                r.hp.mass * config.unbalance.hp_eccentricity,
            ],
            gravity: config.gravity,
            bearing_roughness: 1.0,
            support_lanes: SupportLanes::new(&support_moments),
        }
    }

    /// Diagonal of M: m1, m1, Jd1, Jd1, m2, m2, Jd2, Jd2.
    #[inline]
    pub fn mass(&self) -> &[f64; DOF] {
        &self.mass
    }

    /// The supports, in support order. Read-only: the equations use sums
    /// of them taken in [`Rig::new`].
    #[inline]
    pub fn supports(&self) -> &PerSupport<Support> {
        &self.supports
    }

    /// The damper at each support. Read-only: the equations use a bank
    /// built from them in [`Rig::new`].
    #[inline]
    pub fn dampers(&self) -> &PerSupport<SqueezeFilmDamper> {
        &self.dampers
    }

    /// Each damper's wall at its nominal radius ε_lim·cl, m.
    pub fn nominal_walls(&self) -> PerSupport<f64> {
        self.dampers.map(|d| d.nominal_wall())
    }

    /// 1/m_eff at each damper's journal, 1/m + a²/Jd (1/kg), in support
    /// order: how hard a radial force there accelerates it.
    pub fn journal_mobility(&self) -> PerSupport<f64> {
        self.supports.map(|sup| {
            let b = sup.point.rotor.base();
            self.inv_mass[b] + sup.point.axial * sup.point.axial * self.inv_mass[b + 2]
        })
    }

    /// Each journal's radial offset e from its damper's centre, m.
    #[inline]
    pub fn journal_offsets(&self, q: &[f64]) -> PerSupport<f64> {
        self.supports.map(|sup| {
            let (x, y) = sup.point.of(q);
            x.hypot(y)
        })
    }

    /// Insert, change or remove the bearing's first defect; it acts from
    /// the next evaluation on, and [`Self::defect`] describes it (its
    /// length is span × the radius of the surface that carries it). A
    /// profile without depth or span counts as no defect, as in
    /// [`DefectProfile::from_params`].
    pub(crate) fn set_defect(&mut self, defect: Option<DefectProfile>) {
        let defect = defect.filter(DefectProfile::is_sized);
        self.bearing.defect = defect;
        match defect {
            Some(d) => self.defect = d.params(&self.config.bearing),
            None => self.defect.present = false,
        }
    }

    /// The bearing's first defect now: as configured, or as the last
    /// defect command left it.
    pub fn defect(&self) -> DefectParams {
        self.defect
    }

    /// The dampers switched on in a fresh plant (the configuration's
    /// `enabled` flags), in support order.
    pub fn initial_dampers_on(&self) -> PerSupport<bool> {
        self.config
            .dampers
            .by_support()
            .map(|p| p.enabled)
            .collect()
    }

    /// Relative displacement (dx, dy) of the rings: LP (inner) minus HP (outer).
    #[inline]
    pub fn bearing_offset(&self, q: &[f64]) -> (f64, f64) {
        let (xl, yl) = self.bearing_lp.of(q);
        let (xh, yh) = self.bearing_hp.of(q);
        (xl - xh, yl - yh)
    }

    /// What the equations take from the kinematics `drive` alone, with the
    /// angles' trigonometry from the closed form (three `sin_cos` at once).
    #[inline]
    pub fn phases(&self, drive: &DriveState) -> DrivePhases {
        let cage = self.bearing.cage_angle(drive.lp.angle, drive.hp.angle);
        let [lp, hp, cage] = phasors_of([drive.lp.angle, drive.hp.angle, cage]);
        self.phases_with(drive, lp, hp, cage)
    }

    /// [`Self::phases`] with the cage lagging rolling without slip by
    /// `lag` rad ([`crate::slip`]).
    #[inline]
    pub fn slipped_phases(&self, drive: &DriveState, lag: f64) -> DrivePhases {
        let cage = self.bearing.cage_angle(drive.lp.angle, drive.hp.angle) + lag;
        let [lp, hp, cage] = phasors_of([drive.lp.angle, drive.hp.angle, cage]);
        self.phases_of(drive, lp, hp, cage, lag)
    }

    /// The phases at kinematics `drive` when (cos, sin) of the LP, HP and
    /// cage angles are already known.
    #[inline]
    pub fn phases_with(
        &self,
        drive: &DriveState,
        lp: Phasor,
        hp: Phasor,
        cage: Phasor,
    ) -> DrivePhases {
        self.phases_of(drive, lp, hp, cage, 0.0)
    }

    /// [`Self::phases_with`] for a cage lagging rolling without slip by
    /// `lag` rad, `cage` the phasor of the slipped cage angle.
    #[inline]
    fn phases_of(
        &self,
        drive: &DriveState,
        lp: Phasor,
        hp: Phasor,
        cage: Phasor,
        lag: f64,
    ) -> DrivePhases {
        let (a1, a2) = (drive.lp.angle, drive.hp.angle);
        let cage = self.bearing.slipped_cage_phase_with(cage, a1, a2, lag);
        self.phases_from(drive, lp, hp, cage)
    }

    /// The phases at kinematics `drive` when (cos, sin) of the LP and HP
    /// angles and the cage's phase are already known (the stage clock
    /// advances all three while the rotors hold speed).
    #[inline(always)]
    pub(crate) fn phases_from(
        &self,
        drive: &DriveState,
        lp: Phasor,
        hp: Phasor,
        cage: CagePhase,
    ) -> DrivePhases {
        // Unbalance m·e·(ω²·cos φ + φ̈·sin φ, ω²·sin φ − φ̈·cos φ), and the
        // weight, at the disc centres.
        let disc_force = |j: usize, k: &Kinematics, p: Phasor| {
            let w2 = k.speed * k.speed;
            (
                self.unbalance[j] * (w2 * p.cos + k.accel * p.sin),
                self.unbalance[j] * (w2 * p.sin - k.accel * p.cos)
                    - self.mass[4 * j] * self.gravity,
            )
        };
        let (lp_x, lp_y) = disc_force(0, &drive.lp, lp);
        let (hp_x, hp_y) = disc_force(1, &drive.hp, hp);
        DrivePhases {
            speeds: [drive.lp.speed, drive.hp.speed],
            lp,
            hp,
            cage,
            disc_forces: [lp_x, lp_y, hp_x, hp_y],
        }
    }

    /// Accelerations q̈ for state `s` at the phases `phases` of the rotor
    /// kinematics ([`Self::phases`]) with the dampers switched on
    /// (`dampers_on`, in support order) against their nominal walls, with
    /// the forces that produced them. Allocates nothing.
    #[inline]
    pub fn accelerations(
        &self,
        s: &State,
        phases: &DrivePhases,
        dampers_on: PerSupport<bool>,
    ) -> ([f64; DOF], Forces) {
        let walls = self.nominal_walls();
        let (acc, forces, _) = self.evaluate(s, phases, dampers_on, &walls, usize::MAX);
        (acc, forces)
    }

    /// The equations of motion, with the bearing's roller hint passed in and
    /// out (see [`InterShaftBearing::force_near`]; the result does not
    /// depend on it).
    #[inline(always)]
    pub(crate) fn evaluate(
        &self,
        s: &State,
        phases: &DrivePhases,
        dampers_on: PerSupport<bool>,
        walls: &PerSupport<f64>,
        roller_hint: usize,
    ) -> ([f64; DOF], Forces, usize) {
        let mut dampers = PerSupport::filled(self.supports.len(), DamperForce::default());
        let (acc, bearing, hint) =
            self.accelerations_with::<true>(s, phases, &dampers_on, walls, roller_hint, |i, f| {
                dampers[i] = f
            });
        (acc, Forces { bearing, dampers }, hint)
    }

    /// q̈, the bearing force and the next roller hint; each damper's force
    /// goes to `damper_force(support index, force)` as it is computed, so
    /// the stages of a step, which keep no forces, build none. Always
    /// inlined: the closure and the forces it drops then cost nothing.
    #[inline(always)]
    pub(crate) fn accelerations_with<const KEEP: bool>(
        &self,
        s: &State,
        phases: &DrivePhases,
        dampers_on: &PerSupport<bool>,
        walls: &PerSupport<f64>,
        roller_hint: usize,
        damper_force: impl FnMut(usize, DamperForce),
    ) -> ([f64; DOF], BearingForce, usize) {
        let (q, v) = split_state(s);
        // The bearing's roller walk first, then the dampers switched on,
        // all at once (measured: a few per cent faster with dampers on
        // and off than dampers first). The sums into `gen` keep their
        // order, so the same bits.
        let (dx, dy) = self.bearing_offset(q);
        let (fb, first_roller) = self.bearing.force_near(dx, dy, &phases.cage, roller_hint);
        let mut gen = self.support_lanes.generalised(q, v);
        // The dampers' forces, added in support order by the bank.
        let (walls, on) = (walls.padded(), dampers_on.padded());
        let dampers = (self.damper_bank).add_forces::<KEEP>(q, v, walls, on, &mut gen);
        dampers.each(dampers_on, damper_force);

        self.bearing_hp.add_force(fb.fx, fb.fy, &mut gen);
        self.bearing_lp.add_force(-fb.fx, -fb.fy, &mut gen);

        // Unbalance and gravity act at the disc centres.
        let [lp_x, lp_y, hp_x, hp_y] = phases.disc_forces;
        gen[0] += lp_x;
        gen[1] += lp_y;
        gen[4] += hp_x;
        gen[5] += hp_y;

        // Gyroscopic moments: Jd·θ̈x = −Jp·ω·θ̇y …, Jd·θ̈y = +Jp·ω·θ̇x.
        let [lp_spin, hp_spin] = [0, 1].map(|j| self.polar[j] * phases.speeds[j]);
        gen[2] -= lp_spin * v[3];
        gen[3] += lp_spin * v[2];
        gen[6] -= hp_spin * v[7];
        gen[7] += hp_spin * v[6];

        let mut acc = [0.0; DOF];
        for ((a, g), inv_m) in acc.iter_mut().zip(&gen).zip(&self.inv_mass) {
            *a = g * inv_m;
        }
        (acc, fb, first_roller)
    }

    /// ds/dt = [q̇, q̈] at the phases `phases` ([`Self::phases`]), the
    /// walls nominal (as [`Self::accelerations`]).
    #[inline]
    pub fn derivatives(
        &self,
        s: &State,
        phases: &DrivePhases,
        dampers_on: PerSupport<bool>,
        ds: &mut State,
    ) {
        let walls = self.nominal_walls();
        self.derivatives_near(s, phases, dampers_on, &walls, usize::MAX, ds);
    }

    /// [`Self::derivatives`] with the walls at `walls` and the roller hint
    /// of [`Self::evaluate`]; returns the next hint.
    #[inline(always)]
    pub(crate) fn derivatives_near(
        &self,
        s: &State,
        phases: &DrivePhases,
        dampers_on: PerSupport<bool>,
        walls: &PerSupport<f64>,
        roller_hint: usize,
        ds: &mut State,
    ) -> usize {
        let (acc, _, hint) =
            self.accelerations_with::<false>(s, phases, &dampers_on, walls, roller_hint, |_, _| {});
        let (dq, dv) = ds.split_at_mut(DOF);
        dq.copy_from_slice(&s[DOF..]);
        dv.copy_from_slice(&acc);
        hint
    }

    /// Kinetic energy ½q̇ᵀMq̇ plus the elastic energy of supports, bearing
    /// (at fixed rotor angles) and the wall contacts of the dampers
    /// switched on, their walls at `walls` (J): the energy the unforced
    /// system must not gain.
    pub fn mechanical_energy(
        &self,
        s: &State,
        drive: &DriveState,
        dampers_on: PerSupport<bool>,
        walls: &PerSupport<f64>,
    ) -> f64 {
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
        let offsets = self.journal_offsets(q);
        let wall: f64 = (0..self.dampers.len())
            .filter(|&i| dampers_on[i])
            .map(|i| self.dampers[i].wall_energy(offsets[i], walls[i]))
            .sum();
        kinetic + springs + rollers + wall
    }
}
