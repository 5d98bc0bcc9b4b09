//! A running simulation: the model, its speed program, the state and the
//! clock, advanced by fixed RK4 steps. This is the step loop every front end
//! (the tool, the node, the recorder) drives.

use crate::config::RigConfig;
use crate::model::drive::{Drive, DriveState};
use crate::model::linear::static_equilibrium;
use crate::model::{Forces, Rig, State, DOF, STATE_LEN};
use crate::solver::Rk4;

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

/// The simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The model (dampers may be switched between steps).
    pub rig: Rig,
    /// The speed program (commands take effect from the current time).
    pub drive: Drive,
    state: State,
    steps: u64,
    dt: f64,
    rk4: Rk4<STATE_LEN>,
    wall_contacts: u64,
    /// The instant at the start of the last step, from RK4's first stage.
    step_start: Observation,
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
            Drive::constant(config.drive.initial_lp_speed, config.drive.speed_ratio),
        )
    }

    /// Start from a given state and speed program at t = 0.
    pub fn from_state(rig: Rig, state: State, drive: Drive) -> Self {
        let dt = rig.config.solver.time_step;
        let d0 = drive.at(0.0);
        let (accel, forces) = rig.accelerations(&state, &d0);
        let step_start = Observation {
            time: 0.0,
            state,
            accel,
            forces,
            drive: d0,
        };
        Self {
            rig,
            drive,
            state,
            steps: 0,
            dt,
            rk4: Rk4::default(),
            wall_contacts: 0,
            step_start,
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
        &self.state
    }

    /// Replace the state (e.g. to reset after a blow-up); the step-start
    /// observation becomes that of the new state.
    pub fn set_state(&mut self, state: State) {
        self.state = state;
        self.step_start = self.observe();
    }

    /// Steps that ended with a journal past its damper's eccentricity limit.
    pub fn wall_contacts(&self) -> u64 {
        self.wall_contacts
    }

    /// One RK4 step; the state is checked for blow-up. Its first stage is
    /// kept as [`Self::last_step_start`], so sensors read the instant at
    /// the start of the step without another evaluation.
    #[inline]
    pub fn step(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let (rig, drive) = (&self.rig, &self.drive);
        let d0 = drive.at(t);
        let (accel, forces) = rig.accelerations(&self.state, &d0);
        self.step_start = Observation {
            time: t,
            state: self.state,
            accel,
            forces,
            drive: d0,
        };
        let mut k1 = [0.0; STATE_LEN];
        k1[..DOF].copy_from_slice(&self.state[DOF..]);
        k1[DOF..].copy_from_slice(&accel);
        self.rk4.step_with_slope(
            |t, s, ds| rig.derivatives(s, &drive.at(t), ds),
            t,
            self.dt,
            &mut self.state,
            &k1,
        );
        self.steps += 1;
        self.check()?;
        if self.rig.dampers.iter().any(Option::is_some) {
            self.count_wall_contact();
        }
        Ok(())
    }

    /// Take `n` steps.
    pub fn advance_steps(&mut self, n: u64) -> Result<(), SimError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Advance by (the nearest whole number of steps to) `duration` seconds.
    pub fn advance(&mut self, duration: f64) -> Result<(), SimError> {
        self.advance_steps(self.steps_for(duration))
    }

    /// Steps in `duration` seconds, rounded to the nearest whole step.
    pub fn steps_for(&self, duration: f64) -> u64 {
        (duration / self.dt).round().max(0.0) as u64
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
        let t = self.time();
        let drive = self.drive.at(t);
        let (accel, forces) = self.rig.accelerations(&self.state, &drive);
        Observation {
            time: t,
            state: self.state,
            accel,
            forces,
            drive,
        }
    }

    fn check(&self) -> Result<(), SimError> {
        for (index, &value) in self.state[..DOF].iter().enumerate() {
            // NaN fails this comparison too.
            if value.is_nan() || value.abs() >= BLOW_UP_LIMIT_M {
                return Err(SimError::BlowUp {
                    time: self.time(),
                    index,
                    value,
                    dt: self.dt,
                });
            }
        }
        for (index, &value) in self.state.iter().enumerate().skip(DOF) {
            if !value.is_finite() {
                return Err(SimError::BlowUp {
                    time: self.time(),
                    index,
                    value,
                    dt: self.dt,
                });
            }
        }
        Ok(())
    }

    fn count_wall_contact(&mut self) {
        let q = &self.state[..DOF];
        for (sup, sfd) in self.rig.supports.iter().zip(&self.rig.dampers) {
            if let Some(sfd) = sfd {
                let (x, y) = sup.point.of(q);
                if x.hypot(y) > sfd.eps_limit * sfd.clearance {
                    self.wall_contacts += 1;
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn last_step_start_is_the_instant_before_the_step() {
        let config = RigConfig::preset("defect", &[]).unwrap();
        let mut sim = Simulation::new(&config);
        sim.advance_steps(10).unwrap();
        sim.drive.command(sim.time(), 900.0, 500.0, None);
        let before = sim.observe();
        sim.step().unwrap();
        assert_eq!(sim.last_step_start(), &before);
        assert_eq!(sim.last_step_start().time, 10.0 * sim.dt());
    }
}
