//! The plant: the model, its speed program, the state, the damper switches
//! and the clock, advanced by one fixed RK4 step at a time
//! ([`Simulation::step`]). The step loop that drives it for every front end
//! (the tool, the node, the recorder) is `rotor_session::StepLoop`.

use crate::bearing::DefectProfile;
use crate::config::RigConfig;
use crate::drive::{Drive, DriveState};
use crate::linear::static_equilibrium;
use crate::positions::{PerSupport, MAX_SUPPORTS};
use crate::rig::{DrivePhases, Forces, Rig, State, DOF, STATE_LEN};
use crate::slip::CageSlip;
use crate::solver::{Rk4, Stage};
use crate::wide::Wide;
use stage_clock::StageClock;

mod stage_clock;
#[cfg(test)]
mod tests;

/// Displacements larger than this (m) are taken as a numerical blow-up: the
/// rig's clearances are tenths of a millimetre.
pub const BLOW_UP_LIMIT_M: f64 = 0.05;

/// The state went non-finite or absurd.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    /// A state component is NaN or infinite, or beyond [`BLOW_UP_LIMIT_M`].
    #[error(
        "numerical blow-up at t = {time:.6} s: state[{index}] = {value:e} (time step {dt:e} s)"
    )]
    BlowUp {
        /// Simulated time of the step that failed.
        time: f64,
        /// Offending state index.
        index: usize,
        /// Its value.
        value: f64,
        /// The step used.
        dt: f64,
    },
}

/// Everything observable at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Simulated time, s.
    pub time: f64,
    /// State [q, q̇].
    pub state: State,
    /// Accelerations q̈ from the equations of motion at that state.
    pub accel: [f64; DOF],
    /// Forces at that state.
    pub forces: Forces,
    /// Rotor kinematics.
    pub drive: DriveState,
}

/// The largest rate bound × step a step is taken with: inside RK4's
/// stability region on the negative real axis (to 2.785) and the
/// imaginary axis (to 2.828), with a margin for the bound's first-order
/// reach and for eigenvalues between the axes.
pub const STABLE_RATE_STEP: f64 = 2.0;

/// At most this many sub-steps per step. The film is held at ε_lim and the
/// wall is linear, so the bound never asks for more than a few dozen
/// (PHYSICS.md §8.2); the cap only guards against a configuration that
/// would.
pub const MAX_SUBSTEPS: u32 = 256;

/// What every RK4 stage reads and writes: the state, the stage vectors and
/// the bearing's roller hint, in one block the simulation owns, laid out by
/// the code (C order, from a cache-line start, 832 bytes: under a page).
/// Two addresses less than 4096 bytes apart never share their low 12 bits,
/// so no load of one of these vectors can wait on a store to another (4K
/// aliasing), wherever the loader puts the stack or the allocator the
/// simulation; none of them lives on the stack (k1 included), and their
/// offsets from the rig's constants, in the same [`Simulation`], are fixed
/// when the code is compiled (issue 16;
/// `tests::the_step_data_lie_within_one_aligned_block_under_a_page`).
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct StepData {
    /// The state [q, q̇].
    state: State,
    /// k1…k4 and the stage state.
    stages: Rk4<STATE_LEN>,
    /// The first roller of the bearing's loaded arc at the last evaluation,
    /// where the next one starts looking for it.
    roller_hint: usize,
}

/// The simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The hot data (see [`StepData`]), first.
    hot: StepData,
    rig: Rig,
    dampers_on: PerSupport<bool>,
    /// The speed program (commands take effect from the current time).
    pub drive: Drive,
    steps: u64,
    dt: f64,
    /// Each damper's wall radius, m: nominally ε_lim·cl, further out while
    /// a journal switched on beyond it has not yet come back inside
    /// (PHYSICS.md §8.2, "switching on at any orbit").
    walls: PerSupport<f64>,
    /// Steps that ended with each damper's journal against its wall.
    wall_contacts: PerSupport<u64>,
    /// Each journal's largest e² since [`Self::restart_journal_peaks`], m².
    journal_peak_sq: PerSupport<f64>,
    /// Each journal's largest e² over the records that
    /// [`Self::restart_journal_peaks`] closed since
    /// [`Self::take_journal_peaks`], m².
    closed_peak_sq: PerSupport<f64>,
    /// Steps that needed sub-steps (the film or wall was stiff).
    substepped_steps: u64,
    /// Each damper's radius (m) within which its film is surely stable for
    /// the step, with every damper there at once: see [`stable_film_reach`].
    stable_reach: PerSupport<f64>,
    /// [`Self::surely_stable`]'s two bounds for each support, 0.81·r² on
    /// e² and 0.01·r² on (|v|·h)², r = min(reach, wall); ∞ for a damper
    /// off or a slot past the supports: kept with the walls and switches
    /// ([`Self::refresh_stable_bounds`]), so the test per step is two
    /// compares a damper.
    stable_bounds: [[f64; 2]; MAX_SUPPORTS],
    /// The instant at the start of the last step, from RK4's first stage.
    step_start: Observation,
    /// The rotor trigonometry carried from step to step, updated in place.
    clock: StageClock,
    /// The cage's random slip (`None` without: the presets).
    slip: Option<CageSlip>,
    /// When the present (first) defect appeared, s (`None` without one).
    defect_onset: Option<f64>,
    /// The vector unit the step loops run on ([`Self::run_steps`]).
    wide: Wide,
}

impl Simulation {
    /// Start at the gravity-loaded static equilibrium, at rest, holding the
    /// configured initial speed.
    pub fn new(config: &RigConfig) -> Self {
        let rig = Rig::new(config);
        let mut state = [0.0; STATE_LEN];
        // Without an equilibrium (it exists for every valid configuration)
        // the run simply starts from the centred position.
        if let Ok(q) = static_equilibrium(&rig, 0.0, 0.0) {
            state[..DOF].copy_from_slice(&q);
        }
        Self::from_state(
            rig,
            state,
            Drive::constant(config.drive.initial_lp_speed, config.drive.speed_ratio)
                .with_fluctuation(
                    config.drive.speed_fluctuation,
                    config.drive.speed_fluctuation_seed,
                ),
        )
    }

    /// Start from a given state and speed program at t = 0.
    pub fn from_state(rig: Rig, state: State, drive: Drive) -> Self {
        let dt = rig.config.solver.time_step;
        let d0 = drive.at(0.0);
        let mut slip = CageSlip::new(&rig.config.bearing, dt);
        let clock = StageClock::synchronised(
            &rig,
            &drive,
            0,
            dt,
            slip.as_ref().map_or(0.0, CageSlip::lag),
        );
        let dampers_on = rig.initial_dampers_on();
        let stable_reach = stable_film_reach(&rig, dt);
        let defect_onset = rig.bearing.defect.map(|_| 0.0);
        let walls = seated_walls(&rig, &state, dampers_on, rig.nominal_walls());
        let (accel, forces, _) =
            rig.evaluate(&state, &rig.phases(&d0), dampers_on, &walls, usize::MAX);
        if let Some(slip) = &mut slip {
            slip.carry(forces.bearing.fx.hypot(forces.bearing.fy), true);
        }
        let step_start = Observation {
            time: 0.0,
            state,
            accel,
            forces,
            drive: d0,
        };
        let mut sim = Self {
            hot: StepData {
                state,
                stages: Rk4::default(),
                roller_hint: usize::MAX,
            },
            rig,
            dampers_on,
            drive,
            steps: 0,
            dt,
            walls,
            wall_contacts: PerSupport::filled(dampers_on.len(), 0),
            journal_peak_sq: PerSupport::filled(dampers_on.len(), 0.0),
            closed_peak_sq: PerSupport::filled(dampers_on.len(), 0.0),
            substepped_steps: 0,
            stable_reach,
            stable_bounds: [[f64::INFINITY; 2]; MAX_SUPPORTS],
            step_start,
            clock,
            defect_onset,
            slip,
            wide: Wide::detect(),
        };
        sim.refresh_stable_bounds();
        sim
    }

    /// The vector unit [`Self::run_steps`] runs its loop on (found when the
    /// simulation was made: AVX2 where the processor has it).
    pub fn wide(&self) -> Wide {
        self.wide
    }

    /// Run the step loops on `wide` instead (e.g. [`Wide::baseline`], to
    /// time or compare the baseline build's loop in the same binary): the
    /// results are the same bits either way.
    pub fn set_wide(&mut self, wide: Wide) {
        self.wide = wide;
    }

    /// The configuration of a fresh plant ([`Self::new`]) in this plant's
    /// present condition: the rig's configuration with its defect now
    /// ([`Rig::defect`]), the dampers switched as now, the speed ratio now,
    /// and the commanded LP speed (within its bound) as the initial speed:
    /// what a reset after a blow-up restarts from and a scenario started
    /// now is planned on.
    pub fn config_now(&self) -> RigConfig {
        let mut config = self.rig.config.clone();
        config.defect = self.rig.defect();
        let target = self.drive.lp.target();
        if target.is_finite() {
            config.drive.initial_lp_speed = target.clamp(0.0, config.drive.max_lp_speed);
        }
        config.drive.speed_ratio = self.drive.ratio();
        let on = self.dampers_on.iter().copied();
        for (damper, on) in config.dampers.by_support_mut().zip(on) {
            damper.enabled = on;
        }
        config
    }

    /// When the present (first) defect appeared, s of simulated time (0 for
    /// one in the configuration; `None` without a defect).
    pub fn defect_onset(&self) -> Option<f64> {
        self.defect_onset
    }

    /// The cage's lag behind rolling without slip, rad, and the slip now
    /// (both 0 without slip; [`crate::slip`]).
    pub fn cage_slip(&self) -> (f64, f64) {
        self.slip
            .as_ref()
            .map_or((0.0, 0.0), |s| (s.lag(), s.slip()))
    }

    /// The cage's mean slip now, at the bearing's load (0 without slip;
    /// [`crate::slip`]).
    pub fn mean_slip(&self) -> f64 {
        self.slip.as_ref().map_or(0.0, CageSlip::mean_slip)
    }

    /// The model.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// Which dampers are switched on, in support order.
    pub fn dampers_on(&self) -> PerSupport<bool> {
        self.dampers_on
    }

    /// Switch the dampers (between steps), at any orbit: a damper switched
    /// on with its journal beyond its wall finds the wall where the journal
    /// is (no spring is compressed by the switch, PHYSICS.md §8.2). The
    /// step-start observation becomes that of the new condition.
    ///
    /// `on` has one entry per support ([`Command::check`] refuses any
    /// other length); entries beyond the rig's supports are ignored.
    ///
    /// [`Command::check`]: crate::command::Command::check
    pub fn set_dampers(&mut self, on: PerSupport<bool>) {
        let on = PerSupport::from_fn(self.dampers_on.len(), |i| {
            on.get(i).copied().unwrap_or(false)
        });
        if on != self.dampers_on {
            let switched_on = PerSupport::from_fn(on.len(), |i| on[i] && !self.dampers_on[i]);
            let seated = seated_walls(
                &self.rig,
                &self.hot.state,
                switched_on,
                self.rig.nominal_walls(),
            );
            for i in 0..on.len() {
                if switched_on[i] {
                    self.walls[i] = seated[i];
                }
            }
            self.dampers_on = on;
            self.refresh_stable_bounds();
            self.step_start = self.observe();
        }
    }

    /// Each damper's wall radius now, m (see the field).
    pub fn walls(&self) -> PerSupport<f64> {
        self.walls
    }

    /// Set the bearing surfaces' roughness relative to new (between steps;
    /// checked by `Command::Roughness`): no state of the equations changes.
    pub fn set_bearing_roughness(&mut self, roughness: f64) {
        self.rig.bearing_roughness = roughness;
    }

    /// Insert, change or remove the bearing's first defect (between steps): the
    /// model rebuilds what depends on it. A profile without depth or span
    /// counts as no defect.
    pub fn set_defect(&mut self, defect: Option<DefectProfile>) {
        let old = self.rig.bearing.defect;
        if old != defect {
            self.rig.set_defect(defect);
            // Onset: when it appears; a change of size or place keeps it.
            self.defect_onset = match (old, self.rig.bearing.defect) {
                (_, None) => None,
                (None, Some(_)) => Some(self.time()),
                (Some(_), Some(_)) => self.defect_onset,
            };
            // The clock's phases do not depend on the defect (CagePhase),
            // but a defect that appears, goes or moves restarts them from
            // the closed form, so the instant after it is the closed form's
            // bit for bit; growth (a scenario's, at every step) keeps them.
            let edge = |d: Option<DefectProfile>| d.map(|d| d.initial_angle);
            if edge(old) != edge(defect) {
                self.clock.step = StageClock::INVALID;
            }
        }
    }

    /// Simulated time, s (step count × step, so it never drifts).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The fixed step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The state [q, q̇].
    pub fn state(&self) -> &State {
        &self.hot.state
    }

    /// Replace the state (e.g. to reset after a blow-up); a damper that is
    /// on finds its wall at its journal if the journal lies beyond it (as
    /// at a switch-on), and the step-start observation becomes that of the
    /// new state.
    pub fn set_state(&mut self, state: State) {
        self.hot.state = state;
        let nominal = self.rig.nominal_walls();
        self.walls = seated_walls(&self.rig, &state, self.dampers_on, nominal);
        self.refresh_stable_bounds();
        self.step_start = self.observe();
    }

    /// Steps that ended with a journal against its wall, all dampers.
    pub fn wall_contacts(&self) -> u64 {
        self.wall_contacts.iter().sum()
    }

    /// Steps that ended with each damper's journal against its wall.
    pub fn wall_contacts_by_damper(&self) -> PerSupport<u64> {
        self.wall_contacts
    }

    /// Steps that the film or wall made stiff enough to need sub-steps.
    pub fn substepped_steps(&self) -> u64 {
        self.substepped_steps
    }

    /// Each journal's largest eccentricity ratio e/cl at a step end since
    /// [`Self::restart_journal_peaks`] (or the start), in support order,
    /// whether its damper is on or off (above 1: beyond the clearance).
    pub fn journal_peaks(&self) -> PerSupport<f64> {
        self.eccentricity_ratios(&self.journal_peak_sq)
    }

    /// Start the record of [`Self::journal_peaks`] again from now (a state
    /// message's period); the closed record still counts for
    /// [`Self::take_journal_peaks`].
    pub fn restart_journal_peaks(&mut self) {
        let (closed, peak) = (&mut self.closed_peak_sq, &self.journal_peak_sq);
        for (closed, peak) in closed.iter_mut().zip(peak.iter()) {
            *closed = closed.max(*peak);
        }
        let now = self.rig.journal_offsets(&self.hot.state[..DOF]);
        self.journal_peak_sq = now.map(|e| e * e);
    }

    /// Each journal's largest eccentricity ratio since the last call (a
    /// diagnostics period, spanning any number of
    /// [`Self::restart_journal_peaks`]), in support order.
    pub fn take_journal_peaks(&mut self) -> PerSupport<f64> {
        let (closed, peak) = (&self.closed_peak_sq, &self.journal_peak_sq);
        let all = PerSupport::from_fn(peak.len(), |i| closed[i].max(peak[i]));
        self.closed_peak_sq = PerSupport::filled(peak.len(), 0.0);
        self.eccentricity_ratios(&all)
    }

    /// e/cl of each journal from its e², m².
    fn eccentricity_ratios(&self, offsets_sq: &PerSupport<f64>) -> PerSupport<f64> {
        let clearances = self.rig.dampers().map(|d| d.clearance);
        PerSupport::from_fn(clearances.len(), |i| offsets_sq[i].sqrt() / clearances[i])
    }

    /// Kinetic plus elastic energy (supports, bearing, damper walls), J.
    pub fn mechanical_energy(&self) -> f64 {
        let drive = self.drive.at(self.time());
        self.rig
            .mechanical_energy(&self.hot.state, &drive, self.dampers_on, &self.walls)
    }

    /// One RK4 step; the state is checked for blow-up. Its first stage is
    /// kept as [`Self::last_step_start`], so sensors read the instant at
    /// the start of the step without another evaluation. Where a damper's
    /// film or wall is too stiff for the step, the step is taken as
    /// [`Self::substeps_needed`] equal RK4 sub-steps (PHYSICS.md §8.2).
    /// Compiled for the baseline unit: many steps run faster as one
    /// [`Self::run_steps`] (or [`Self::advance_steps`]).
    #[inline]
    pub fn step(&mut self) -> Result<(), SimError> {
        self.step_inlined()
    }

    /// [`Self::step`], inlined into every loop that takes it (so that the
    /// loop of [`Self::run_steps`] compiles all of it for its unit).
    #[inline(always)]
    fn step_inlined(&mut self) -> Result<(), SimError> {
        if !self.clock.is_at(self.steps, &self.drive) {
            self.synchronise_clock();
        }
        let on = self.dampers_on;
        // The first stage at the clock's instant, written straight into the
        // step-start observation (the forces of the dampers switched off
        // stay zero there from the switch, `set_dampers`), then the clock
        // moves on: the evaluation reads neither the clock's advance nor
        // the slip it carries.
        let Self {
            hot,
            rig,
            clock,
            step_start,
            walls,
            ..
        } = self;
        let (accel, bearing, mut hint) = rig.accelerations_with::<true>(
            &hot.state,
            &clock.now,
            &on,
            walls,
            hot.roller_hint,
            |i, f| step_start.forces.dampers[i] = f,
        );
        step_start.time = self.steps as f64 * self.dt;
        step_start.state = hot.state;
        step_start.accel = accel;
        step_start.forces.bearing = bearing;
        step_start.drive = clock.now_drive;
        let k1 = hot.stages.first_slope_mut();
        k1[..DOF].copy_from_slice(&hot.state[DOF..]);
        k1[DOF..].copy_from_slice(&accel);
        let mid = self
            .clock
            .advance(&self.rig, &self.drive, self.dt, self.slip.as_mut());
        if let Some(slip) = &mut self.slip {
            slip.carry(bearing.fx.hypot(bearing.fy), false);
        }
        let (walls, end) = (&self.walls, &self.clock.now);
        let any_on = on.iter().any(|&on| on);
        let substeps = if any_on { self.substeps_needed() } else { 1 };
        if substeps == 1 {
            let (rig, end, hot) = (&self.rig, &self.clock.now, &mut self.hot);
            hot.stages.step_from_first_slope(
                #[inline(always)]
                |stage, s, ds| {
                    let phases = match stage {
                        Stage::Midpoint => &mid,
                        Stage::End => end,
                    };
                    hint = rig.derivatives_near(s, phases, on, walls, hint, ds);
                },
                self.dt,
                &mut hot.state,
            );
        } else {
            let k1 = *self.hot.stages.first_slope_mut();
            hint = self.substeps(substeps, k1, *end, hint);
            self.substepped_steps += 1;
        }
        self.hot.roller_hint = hint;
        self.steps += 1;
        self.check()?;
        self.record_journals(any_on);
        Ok(())
    }

    /// The clock from the closed form at the present step (the speed
    /// program changed, or the clock was invalidated).
    #[cold]
    fn synchronise_clock(&mut self) {
        let lag = self.cage_slip().0;
        self.clock = StageClock::synchronised(&self.rig, &self.drive, self.steps, self.dt, lag);
    }

    /// The RK4 sub-steps that keep this step stable: the step's stiffest
    /// rate bound ρ = Σ c_i·μ_i + max √(k_wall·μ_i) over the dampers on
    /// (c_i the film's damping bound at the eccentricity the journal can
    /// reach within the step, μ_i = 1/m_eff at the journal; the wall term
    /// where it can reach its wall) kept to ρ·h ≤ [`STABLE_RATE_STEP`].
    /// One (no cost) where no damper is near its wall.
    /// Inlined into the step (its common case is a few comparisons); the
    /// bound itself is out of line.
    #[inline(always)]
    pub fn substeps_needed(&self) -> u32 {
        if self.surely_stable() {
            1
        } else {
            self.substeps_by_bound()
        }
    }

    /// The common case, without a square root or a division: every damper
    /// on has its journal, and where it can get within the step, inside
    /// both its wall and its [`Self::stable_reach`] radius r. Sufficient
    /// for [`Self::substeps_by_bound`] to give one: e < 0.9·r and |v|·h <
    /// 0.1·r give e + |v|·h < r.
    #[inline(always)]
    fn surely_stable(&self) -> bool {
        let (q, v) = self.hot.state.split_at(DOF);
        let dt_sq = self.dt * self.dt;
        let supports = self.rig.supports();
        // No branch: the dampers off have bounds ∞.
        let mut stable = true;
        for (sup, [offset_sq, travel_sq]) in supports.iter().zip(&self.stable_bounds) {
            let ((x, y), (vx, vy)) = (sup.point.of(q), sup.point.of(v));
            stable &= (x * x + y * y < *offset_sq) & ((vx * vx + vy * vy) * dt_sq < *travel_sq);
        }
        stable
    }

    /// [`Self::stable_bounds`] from the walls and switches now.
    fn refresh_stable_bounds(&mut self) {
        let mut bounds = [[f64::INFINITY; 2]; MAX_SUPPORTS];
        for (i, bound) in bounds.iter_mut().enumerate().take(self.dampers_on.len()) {
            if self.dampers_on[i] {
                let r = self.stable_reach[i].min(self.walls[i]);
                *bound = [0.81 * r * r, 0.01 * r * r];
            }
        }
        self.stable_bounds = bounds;
    }

    /// [`Self::substeps_needed`] from each damper's bound.
    // One index over the parallel per-damper arrays reads plainest.
    #[allow(clippy::needless_range_loop)]
    #[inline(never)]
    fn substeps_by_bound(&self) -> u32 {
        let (q, v) = self.hot.state.split_at(DOF);
        let mobility = self.rig.journal_mobility();
        let (mut damping_rate, mut wall_rate) = (0.0_f64, 0.0_f64);
        for i in 0..self.dampers_on.len() {
            if !self.dampers_on[i] {
                continue;
            }
            let (sfd, point) = (&self.rig.dampers()[i], self.rig.supports()[i].point);
            let (x, y) = point.of(q);
            let (vx, vy) = point.of(v);
            // How far out the journal can get within the step, to first
            // order (√, not `hypot`: microns and m/s, nowhere near overflow).
            let reach = (x * x + y * y).sqrt() + (vx * vx + vy * vy).sqrt() * self.dt;
            damping_rate += sfd.damping_bound(reach / sfd.clearance) * mobility[i];
            if reach > self.walls[i] {
                wall_rate = wall_rate.max((sfd.wall_stiffness * mobility[i]).sqrt());
            }
        }
        let rate_step = (damping_rate + wall_rate) * self.dt;
        if rate_step <= STABLE_RATE_STEP {
            1
        } else {
            ((rate_step / STABLE_RATE_STEP).ceil() as u32).min(MAX_SUBSTEPS)
        }
    }

    /// The step as `n` equal RK4 sub-steps from first stage `k1`, the
    /// sub-steps' stage times from the closed form but the step's end,
    /// which is the clock's (`end`). Returns the roller hint. Rare: only
    /// near a wall, so kept out of the plain step's code.
    #[cold]
    fn substeps(&mut self, n: u32, k1: State, end: DrivePhases, mut hint: usize) -> usize {
        let (rig, on, walls) = (&self.rig, self.dampers_on, self.walls);
        let h = self.dt / n as f64;
        let t0 = self.steps as f64 * self.dt;
        let phases_at = |t: f64| rig.phases(&self.drive.at(t));
        let mut k1 = k1;
        for j in 0..n {
            let t = t0 + j as f64 * h;
            let mid = phases_at(t + 0.5 * h);
            let sub_end = if j + 1 == n { end } else { phases_at(t + h) };
            if j > 0 {
                let start = phases_at(t);
                hint = rig.derivatives_near(&self.hot.state, &start, on, &walls, hint, &mut k1);
            }
            self.hot.stages.step_by_stages(
                |stage, s, ds| {
                    let phases = match stage {
                        Stage::Midpoint => &mid,
                        Stage::End => &sub_end,
                    };
                    hint = rig.derivatives_near(s, phases, on, &walls, hint, ds);
                },
                h,
                &mut self.hot.state,
                &k1,
            );
        }
        hint
    }

    /// After a step: each journal's peak, and for the dampers on, wall
    /// contact counts and the walls' return toward nominal (a wall seated
    /// beyond nominal follows the journal in, never out).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // as in `substeps_by_bound`
    fn record_journals(&mut self, any_on: bool) {
        let q = &self.hot.state[..DOF];
        let mut offsets_sq = [0.0; MAX_SUPPORTS];
        for (i, sup) in self.rig.supports().iter().enumerate() {
            let (x, y) = sup.point.of(q);
            offsets_sq[i] = x * x + y * y;
            self.journal_peak_sq[i] = self.journal_peak_sq[i].max(offsets_sq[i]);
        }
        if !any_on {
            return;
        }
        for i in 0..self.dampers_on.len() {
            if self.dampers_on[i] {
                let wall = self.walls[i];
                let nominal = self.rig.dampers()[i].nominal_wall();
                if offsets_sq[i] > wall * wall {
                    self.wall_contacts[i] += 1;
                } else if wall > nominal {
                    // (At the nominal wall the clamp gives it again: no root.)
                    self.walls[i] = offsets_sq[i].sqrt().clamp(nominal, wall);
                    self.refresh_stable_bounds();
                }
            }
        }
    }

    /// The kinematics and phases now: the clock's, which the last step
    /// computed for its end, if the speed program is unchanged since (the
    /// next step's first stage and [`Self::observe`] then agree exactly),
    /// else the closed form.
    fn current_phases(&self) -> (DriveState, DrivePhases) {
        if self.clock.is_at(self.steps, &self.drive) {
            (self.clock.now_drive, self.clock.now)
        } else {
            let drive = self.drive.at(self.time());
            (drive, self.rig.slipped_phases(&drive, self.cage_slip().0))
        }
    }

    /// Take `n` steps ([`Self::run_steps`] with nothing around them).
    pub fn advance_steps(&mut self, n: u64) -> Result<(), SimError> {
        self.run_steps(n, |_| {}, |_| Ok::<(), SimError>(()))
    }

    /// Take `n` steps as one loop compiled for the vector unit of
    /// [`Self::wide`] (AVX2 where the processor has it; the same bits as
    /// the baseline loop): `before(self)` at the top of each step (the
    /// commands due), then [`Self::step`], then `after(self)` (an observer
    /// of [`Self::last_step_start`]). Both closures are inlined into the
    /// loop too. Stops at the first error, a step's (as `E`) or `after`'s;
    /// the steps before it have happened.
    #[inline]
    pub fn run_steps<E: From<SimError>>(
        &mut self,
        n: u64,
        mut before: impl FnMut(&mut Self),
        mut after: impl FnMut(&Self) -> Result<(), E>,
    ) -> Result<(), E> {
        let wide = self.wide;
        wide.run(
            #[inline(always)]
            move || {
                for _ in 0..n {
                    before(self);
                    self.step_inlined()?;
                    after(self)?;
                }
                Ok(())
            },
        )
    }

    /// Advance by (the nearest whole number of steps to) `duration` seconds.
    pub fn advance(&mut self, duration: f64) -> Result<(), SimError> {
        self.advance_steps(self.steps_for(duration))
    }

    /// Steps in `duration` seconds at this plant's step ([`steps_in`]).
    pub fn steps_for(&self, duration: f64) -> u64 {
        steps_in(duration, self.dt)
    }

    /// The instant at the start of the last step (time, state, q̈, forces,
    /// drive), exactly as RK4's first stage saw it: after step n it is the
    /// observation of step boundary n − 1, at no extra cost. Before the
    /// first step it is the initial instant.
    pub fn last_step_start(&self) -> &Observation {
        &self.step_start
    }

    /// What the sensors would see now (one evaluation of the equations).
    pub fn observe(&self) -> Observation {
        let (drive, phases) = self.current_phases();
        let (accel, forces, _) = self.rig.evaluate(
            &self.hot.state,
            &phases,
            self.dampers_on,
            &self.walls,
            self.hot.roller_hint,
        );
        Observation {
            time: self.time(),
            state: self.hot.state,
            accel,
            forces,
            drive,
        }
    }

    #[inline(always)]
    fn check(&self) -> Result<(), SimError> {
        // One comparison per component (NaN fails `<` too): displacements
        // below the blow-up limit, velocities finite. The passing case
        // folds without branches; only a failure looks for the index.
        let within = |i: usize, x: f64| {
            let limit = if i < DOF {
                BLOW_UP_LIMIT_M
            } else {
                f64::INFINITY
            };
            x.abs() < limit
        };
        let (q, v) = self.hot.state.split_at(DOF);
        let sane = q.iter().fold(true, |ok, &x| ok & within(0, x))
            & v.iter().fold(true, |ok, &x| ok & within(DOF, x));
        if sane {
            return Ok(());
        }
        let (index, &value) = (self.hot.state.iter().enumerate())
            .find(|&(i, &x)| !within(i, x))
            .expect("a component failed the check");
        Err(SimError::BlowUp {
            time: self.time(),
            index,
            value,
            dt: self.dt,
        })
    }
}

/// Whole steps of `dt` in `duration` seconds: the one rule by which every
/// front end turns simulated time into a step count. `duration / dt` is
/// rounded to the nearest whole number (halves away from zero), so a
/// duration that is a whole number of steps in decimal but not in binary
/// counts exactly (0.145 s at 1/51200 s is 7423.999999999999 steps in
/// floating point: 7424). Not finite or ≤ 0 (also an unusable `dt`): 0;
/// a count beyond `u64` saturates at `u64::MAX`.
pub fn steps_in(duration: f64, dt: f64) -> u64 {
    let steps = (duration / dt).round();
    if steps.is_finite() && steps > 0.0 {
        // `as` saturates at u64::MAX.
        steps as u64
    } else {
        0
    }
}

/// The walls `walls` of the dampers `on`, each moved out to its journal
/// where the journal lies beyond it: the radius at which a damper switched
/// on (or a state set) finds its wall without compressing it.
/// Each damper's radius ε_s·cl, m, for the largest ε_s at which the
/// step's film bound Σ c_i(ε_s)·μ_i·h over all the dampers (so over any
/// set of them on) stays within [`STABLE_RATE_STEP`] (∞ if it does up to
/// every eccentricity limit; 0 if not even centred journals do). A journal
/// that can reach no further than this, nor than its wall, needs no
/// sub-steps ([`Simulation::surely_stable`]).
fn stable_film_reach(rig: &Rig, dt: f64) -> PerSupport<f64> {
    let mobility = rig.journal_mobility();
    let rate_step = |eps: f64| -> f64 {
        let rate: f64 = (rig.dampers().iter().zip(mobility.iter()))
            .map(|(sfd, mu)| sfd.damping_bound(eps) * mu)
            .sum();
        rate * dt
    };
    let top = rig
        .dampers()
        .iter()
        .map(|sfd| sfd.eps_limit)
        .fold(0.0, f64::max);
    let eps_safe = if rate_step(top) <= STABLE_RATE_STEP {
        f64::INFINITY
    } else if rate_step(0.0) > STABLE_RATE_STEP {
        0.0
    } else {
        // Bisection on the bound, which grows with ε; the margin covers
        // the roundings of e/cl and of the sum in the step's own bound.
        let (mut lo, mut hi) = (0.0, top);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if rate_step(mid) <= STABLE_RATE_STEP {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo * (1.0 - 1e-6)
    };
    rig.dampers().map(|sfd| eps_safe * sfd.clearance)
}

fn seated_walls(
    rig: &Rig,
    state: &State,
    on: PerSupport<bool>,
    walls: PerSupport<f64>,
) -> PerSupport<f64> {
    let offsets = rig.journal_offsets(&state[..DOF]);
    PerSupport::from_fn(walls.len(), |i| {
        if on[i] && offsets[i].is_finite() {
            walls[i].max(offsets[i])
        } else {
            walls[i]
        }
    })
}
