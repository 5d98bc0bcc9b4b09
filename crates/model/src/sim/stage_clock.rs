//! The rotor kinematics and phases carried from step to step (the stage
//! clock of [`super::Simulation`]).

use crate::drive::{Drive, DriveState, DriveVersion, Hold};
use crate::fastmath::Phasor;
use crate::rig::{DrivePhases, Rig};
use crate::slip::CageSlip;

/// Steps between resynchronisations of the rotating phasors with the
/// closed form: each rotation adds about an ulp to an angle, so 512
/// half-step rotations stay within about 1e-13 rad, and a resync costs
/// three `sin_cos` per 256 steps.
pub(super) const RESYNC_STEPS: u32 = 256;

/// The rotor kinematics and phases at the end of the last step (the start
/// of the next one), and how to advance them while both rotors hold speed.
/// RK4's stage times lie on a grid of spacing h/2 (k2 and k3 share the
/// midpoint, a step's k4 and the next step's k1 its end), so each step
/// needs the phases at two new instants; at constant speed ω each angle
/// grows by ω·h/2 between them, a fixed rotation.
#[derive(Debug, Clone, Copy)]
pub(super) struct StageClock {
    /// The speed program the phases are computed for (its version: the
    /// step passes the program itself).
    pub(super) program: DriveVersion,
    /// The step count at which `now` is the current instant
    /// ([`StageClock::INVALID`] after a change that invalidates it).
    pub(super) step: u64,
    /// The kinematics then.
    pub(super) now_drive: DriveState,
    /// The phases then: the next step's first stage uses exactly these.
    pub(super) now: DrivePhases,
    /// How the phases move in h/2 while both rotors hold speed.
    pub(super) half_step: Option<HalfStep>,
    /// Steps since the phasors were last taken from the closed form.
    pub(super) since_sync: u32,
}

/// The phases' motion over half a step at constant rotor speeds.
#[derive(Debug, Clone, Copy)]
pub(super) struct HalfStep {
    /// e^{iω·h/2} of the LP rotor, the HP rotor and the cage.
    rotations: [Phasor; 3],
    /// The cage phase's angles' growth ([`crate::bearing::CagePhase::advanced`]).
    cage_turns: [f64; 3],
    /// The LP and HP rotors' holds: their kinematics, as the program's.
    holds: [Hold; 2],
}

impl StageClock {
    /// A step count no simulation reaches.
    pub(super) const INVALID: u64 = u64::MAX;

    /// The clock at step `step` of program `drive`, from the closed form,
    /// the cage lagging rolling without slip by `cage_lag`.
    pub(super) fn synchronised(
        rig: &Rig,
        drive: &Drive,
        step: u64,
        dt: f64,
        cage_lag: f64,
    ) -> Self {
        let now_drive = drive.at(step as f64 * dt);
        Self {
            program: drive.version(),
            step,
            now_drive,
            now: rig.slipped_phases(&now_drive, cage_lag),
            half_step: None,
            since_sync: 0,
        }
    }

    /// Whether the clock holds step `step` of program `drive`.
    #[inline(always)]
    pub(super) fn is_at(&self, step: u64, drive: &Drive) -> bool {
        self.step == step && self.program == drive.version()
    }

    /// Advance by one step of `dt` of program `drive` (the clock's,
    /// [`Self::is_at`]): returns the phases at the step's
    /// midpoint, and `now` becomes its end. While both rotors hold speed the
    /// phasors are rotated (and every [`RESYNC_STEPS`] steps the end is
    /// taken from the closed form); during a ramp, the closed form at both
    /// instants.
    #[inline(always)]
    pub(super) fn advance(
        &mut self,
        rig: &Rig,
        drive: &Drive,
        dt: f64,
        slip: Option<&mut CageSlip>,
    ) -> DrivePhases {
        let t = self.step as f64 * dt;
        let (t_mid, t_end) = (t + 0.5 * dt, (self.step + 1) as f64 * dt);
        if let Some(slip) = slip {
            let (mid_drive, end_drive) = (drive.at(t_mid), drive.at(t_end));
            // A slipping cage turns at no constant speed: the closed form
            // at both instants, with the lag the slip process reaches there.
            let rolling =
                |d: &DriveState| rig.bearing.cage_speed(d.lp.speed, d.hp.speed) - d.lp.speed;
            let lag_mid = slip.advance(0.5 * dt, rolling(&self.now_drive), rolling(&mid_drive));
            let lag_end = slip.advance(0.5 * dt, rolling(&mid_drive), rolling(&end_drive));
            self.half_step = None;
            self.step += 1;
            self.now_drive = end_drive;
            self.now = rig.slipped_phases(&end_drive, lag_end);
            return rig.slipped_phases(&mid_drive, lag_mid);
        }
        // A hold, once reached, lasts as long as the clock's program (a new
        // one resynchronises the clock, which clears `half_step`).
        if self.half_step.is_some() {
            self.since_sync += 1;
        } else if drive.holds_from(t) {
            let (lp, hp) = (self.now_drive.lp.speed, self.now_drive.hp.speed);
            let cage = rig.bearing.cage_speed(lp, hp);
            self.since_sync = 0;
            let half = 0.5 * dt;
            self.half_step = Some(HalfStep {
                rotations: [lp, hp, cage].map(|w| Phasor::of_angle(w * half)),
                cage_turns: rig.bearing.cage_phase_rates(lp, hp).map(|w| w * half),
                holds: drive.holds(),
            });
        }
        self.step += 1;
        let Some(rotation) = &self.half_step else {
            let (mid_drive, end_drive) = (drive.at(t_mid), drive.at(t_end));
            self.now_drive = end_drive;
            self.now = rig.phases(&end_drive);
            return rig.phases(&mid_drive);
        };
        let (mid_drive, end_drive) = (rotation.drive_at(t_mid), rotation.drive_at(t_end));
        self.now_drive = end_drive;
        let mid = rotation.rotate(rig, &self.now, &mid_drive);
        // Assigned in each branch, not as one value of the `if`: that
        // would be built on the stack by scalar stores and copied by
        // vector loads, which cannot take their data from those stores.
        if self.since_sync + 1 >= RESYNC_STEPS {
            self.since_sync = 0;
            self.now = rig.phases(&end_drive);
        } else {
            self.now = rotation.rotate(rig, &mid, &end_drive);
        }
        mid
    }
}

impl HalfStep {
    /// The program's kinematics at `t` (the same bits as [`Drive::at`]).
    #[inline(always)]
    fn drive_at(&self, t: f64) -> DriveState {
        let [lp, hp] = &self.holds;
        DriveState {
            lp: lp.at(t),
            hp: hp.at(t),
        }
    }

    /// The phases `p` half a step later, at kinematics `drive`. The cage's
    /// angles grow by fixed sums as its phasor turns (no wrap of a large
    /// angle), like the phasors resynchronised with the closed form every
    /// [`RESYNC_STEPS`].
    #[inline(always)]
    fn rotate(&self, rig: &Rig, p: &DrivePhases, drive: &DriveState) -> DrivePhases {
        let [lp, hp, cage] = self.rotations;
        let cage = p.cage.advanced(p.cage.cage.rotated(cage), self.cage_turns);
        rig.phases_from(drive, p.lp.rotated(lp), p.hp.rotated(hp), cage)
    }
}
