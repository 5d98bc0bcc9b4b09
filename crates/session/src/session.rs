//! The ROS-free part of the node's tick, shared by the node and the
//! recorder (`rotor-rig record`) so that the two cannot disagree: advance
//! the simulation (with the scenario's commands, if any), run the
//! acquisition, and turn every finished block, every state instant (at
//! `node.state_rate_hz` of simulated time) and the clock at the end of each
//! tick into the messages of [`crate::interface`], handed to an [`Outputs`]
//! sink with their topic.

use std::f64::consts::TAU;

use crate::diagnosis::RigTruth;
use crate::interface::{Clock, Header, RigState, SampleBlock, Time, Topic};
use crate::setup::RigSetup;
use crate::step_loop::{LoopError, StepLoop};
use rotor_measurement::{Acquisition, AcquisitionError, Block, SensorSet};
use rotor_model::command::{Command, CommandError};
use rotor_model::sim::SimError;
use rotor_model::sim::Simulation;
use rotor_model::steps_in;
use rotor_model::PerSupport;
use rotor_scenario::{GroundTruth, Scenario, ScenarioError, ScenarioRunner, TimedCommand};

/// Where the finished messages go (DDS publishers, a bag writer, a test).
pub trait Outputs {
    /// A finished sample block of sensor set `set` on its `topic`
    /// ([`Topic::of_set`]); the block's samples are moved into `msg.data`.
    fn block(&mut self, topic: &'static Topic, set: &'static SensorSet, msg: SampleBlock);
    /// The state at one of its instants ([`Topic::STATE`]).
    fn state(&mut self, msg: RigState);
    /// The clock at the end of a tick ([`Topic::CLOCK`]).
    fn clock(&mut self, msg: Clock);
    /// The ground truth at each state instant, right after its state
    /// ([`Topic::TRUTH`]); a sink that has no use for it (a benchmark)
    /// leaves the default, which drops it.
    fn truth(&mut self, msg: RigTruth) {
        let _ = msg;
    }
}

/// Values of [`RigState`] that only the node knows (0 in a recording).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StateExtras {
    /// Measured real-time factor.
    pub real_time_factor: f64,
    /// Overruns so far.
    pub overruns: u64,
    /// Refused commands so far.
    pub refused_commands: u64,
}

/// A step of the loop failed; the unfinished blocks are dropped by the
/// caller's [`RigSession::restart`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StepError {
    /// The simulation blew up.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A sample came out non-finite.
    #[error(transparent)]
    Acquisition(#[from] AcquisitionError),
}

/// A session could not start.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The acquisition set-up.
    #[error(transparent)]
    Acquisition(#[from] AcquisitionError),
    /// The scenario cannot run on this rig.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// The simulated rig, its sensors, its scenario and its message schedule.
#[derive(Debug, Clone)]
pub struct RigSession {
    steps: StepLoop,
    acq: Acquisition,
    /// What the node adds to each state message.
    pub extras: StateExtras,
    stamp_offset_ns: i128,
    state_rate_hz: f64,
    next_state_step: u64,
    /// Simulated time asked for but not yet given as a step, s.
    carry_s: f64,
    /// Each set's message without its stamp and data, in set order.
    templates: Vec<SampleBlock>,
}

impl RigSession {
    /// A session at the configuration's start, running `scenario` from
    /// t = 0 if given (checked here: refused before anything runs). Stamps
    /// are `stamp_offset_ns` + simulated time (0: simulated time itself).
    pub fn new(
        setup: &RigSetup,
        scenario: Option<&Scenario>,
        stamp_offset_ns: i128,
    ) -> Result<Self, SessionError> {
        let acq = setup.acquisition()?;
        let sim = Simulation::new(&setup.rig);
        let runner = scenario.map(|s| ScenarioRunner::new(s, &sim)).transpose()?;
        let rate = setup.acquisition.sample_rate_hz;
        let templates = acq
            .sets()
            .iter()
            .map(|set| SampleBlock {
                header: Header {
                    stamp: Time::ZERO,
                    frame_id: set.set().frame_id.to_string(),
                },
                sample_rate_hz: rate,
                channel_names: set
                    .chain()
                    .channel_specs()
                    .iter()
                    .map(|c| c.name.clone())
                    .collect(),
                unit: set.set().unit.to_string(),
                samples_per_channel: setup.acquisition.block_size,
                data: Vec::new(),
            })
            .collect();
        Ok(Self {
            steps: StepLoop::new(sim, runner),
            acq,
            extras: StateExtras::default(),
            stamp_offset_ns,
            state_rate_hz: setup.node.state_rate_hz,
            next_state_step: 0,
            carry_s: 0.0,
            templates,
        })
    }

    /// The plant (read only: it changes through [`Self::submit`]).
    pub fn sim(&self) -> &Simulation {
        self.steps.sim()
    }

    /// The acquisition (its step count is the run's timeline).
    pub fn acquisition(&self) -> &Acquisition {
        &self.acq
    }

    /// Validate `command` against the plant as it stands and, if it is
    /// accepted, queue it for the top of the next step
    /// ([`StepLoop::submit`]): the one entry for topics and parameter sets
    /// (scenarios go through the same validation in their runner).
    pub fn submit(&mut self, command: Command) -> Result<(), CommandError> {
        self.steps.submit(command)
    }

    /// The commands the plant refused when they came due, since the last
    /// call (scenario commands, with their line in the scenario file).
    pub fn take_refusals(&mut self) -> Vec<(TimedCommand, CommandError)> {
        self.steps.take_refusals()
    }

    /// Each journal's largest eccentricity ratio e/cl since the last call
    /// (for a diagnostics period), in support order.
    pub fn take_journal_peaks(&mut self) -> PerSupport<f64> {
        self.steps.take_journal_peaks()
    }

    /// The stamp of simulated time `sim_ns`.
    pub fn stamp(&self, sim_ns: u128) -> Time {
        let ns = i128::try_from(sim_ns).unwrap_or(i128::MAX);
        let total = self.stamp_offset_ns.saturating_add(ns);
        Time::from_nanos(i64::try_from(total).unwrap_or(i64::MAX))
    }

    /// Simulated time since the start of the run, ns.
    pub fn sim_nanos(&self) -> u128 {
        self.acq.time_nanos()
    }

    /// Whether a scenario runs and has ended (the rig then holds as it is).
    pub fn scenario_finished(&self) -> bool {
        self.steps
            .runner()
            .is_some_and(|r| r.finished(self.steps.sim()))
    }

    /// Steps of the scenario still to run (`None` without a scenario).
    pub fn scenario_remaining_steps(&self) -> Option<u64> {
        self.steps
            .runner()
            .map(|r| r.remaining_steps(self.steps.sim()))
    }

    /// Steps for `seconds` of simulated time by the plant's rule
    /// ([`steps_in`]), the time the whole steps leave over (at most half a
    /// step either way) carried to the next call, so no time is lost.
    /// Not finite or ≤ 0 gives 0 steps (and no carry); a count beyond
    /// `u64` saturates, so the caller must advance in bounded chunks.
    pub fn steps_for(&mut self, seconds: f64) -> u64 {
        let dt = self.steps.sim().dt();
        let wanted = seconds + self.carry_s;
        let steps = steps_in(wanted, dt);
        self.carry_s = if wanted.is_finite() && wanted > 0.0 {
            (wanted - steps as f64 * dt).clamp(-0.5 * dt, 0.5 * dt)
        } else {
            0.0
        };
        steps
    }

    /// One tick: advance `steps` steps ([`Self::advance`]), then the clock.
    pub fn tick(&mut self, steps: u64, out: &mut impl Outputs) -> Result<(), StepError> {
        self.advance(steps, out)?;
        out.clock(self.clock());
        Ok(())
    }

    /// The clock message now.
    pub fn clock(&self) -> Clock {
        Clock {
            clock: self.stamp(self.acq.time_nanos()),
        }
    }

    /// Advance by `steps` integration steps, handing every finished block
    /// and every state instant reached to `out`. The scenario's commands
    /// apply before the steps they are due at. On an error (a blow-up) the
    /// unfinished blocks are dropped by the caller's [`Self::restart`].
    pub fn advance(&mut self, steps: u64, out: &mut impl Outputs) -> Result<(), StepError> {
        let mut remaining = steps;
        loop {
            let to_state = self.next_state_step.saturating_sub(self.acq.step());
            let k = remaining.min(to_state);
            {
                let Self {
                    steps,
                    acq,
                    templates,
                    stamp_offset_ns,
                    ..
                } = self;
                let offset = *stamp_offset_ns;
                let mut sink = |b: Block| {
                    // The acquisition's sets are in table order.
                    let Some(t) = templates.get(b.set.index()) else {
                        return;
                    };
                    let ns = i128::try_from(b.start_nanos()).unwrap_or(i128::MAX);
                    let stamp = Time::from_nanos(
                        i64::try_from(offset.saturating_add(ns)).unwrap_or(i64::MAX),
                    );
                    let msg = SampleBlock {
                        header: Header {
                            stamp,
                            frame_id: t.header.frame_id.clone(),
                        },
                        sample_rate_hz: t.sample_rate_hz,
                        channel_names: t.channel_names.clone(),
                        unit: t.unit.clone(),
                        samples_per_channel: b.samples_per_channel as u32,
                        data: b.data,
                    };
                    out.block(Topic::of_set(b.set), b.set, msg);
                };
                steps
                    .run(k, |rig, instant| acq.feed(rig, instant, &mut sink))
                    .map_err(|e| match e {
                        LoopError::Sim(e) => StepError::Sim(e),
                        LoopError::Observer(e) => StepError::Acquisition(e),
                    })?;
            }
            remaining -= k;
            if self.acq.step() == self.next_state_step {
                out.state(self.state());
                out.truth(self.truth());
                // Each state message carries the peaks of its own period.
                self.steps.restart_journal_peaks();
                self.next_state_step = self.state_step_at_or_after(self.acq.step() + 1);
            }
            if remaining == 0 {
                return Ok(());
            }
        }
    }

    /// After a blow-up: continue with the fresh simulation `sim` at the
    /// next block boundary (the unfinished blocks are dropped); the
    /// scenario is dropped. Returns the global step where `sim` starts.
    pub fn restart(&mut self, sim: Simulation) -> u64 {
        self.steps.restart(sim);
        let at = self.acq.restart();
        self.next_state_step = self.state_step_at_or_after(at);
        at
    }

    /// The global step of the first state instant at or after `step`.
    fn state_step_at_or_after(&self, step: u64) -> u64 {
        let steps_per_state = self.acq.step_clock().rate_hz() / self.state_rate_hz;
        let mut j = (step as f64 / steps_per_state).floor();
        loop {
            let s = (j * steps_per_state).round();
            if s >= step as f64 {
                return s as u64;
            }
            j += 1.0;
        }
    }

    /// The truth message now ([`RigTruth::of`]), stamped as
    /// [`Self::state`].
    pub fn truth(&self) -> RigTruth {
        let sim = self.steps.sim();
        let sim_ns = self.acq.time_nanos();
        let header = Header {
            stamp: self.stamp(sim_ns),
            frame_id: "rig".into(),
        };
        let life = self.steps.runner().and_then(|r| r.life(sim));
        let truth = GroundTruth::of(sim).with_life(life);
        RigTruth::of(sim, &truth, header, sim_ns as f64 * 1e-9)
    }

    /// The state message now: the ground truth ([`GroundTruth::of`]) of
    /// the simulation as it stands, stamped at the present step.
    pub fn state(&self) -> RigState {
        let g = GroundTruth::of(self.steps.sim());
        let f = g.frequencies;
        let sim_ns = self.acq.time_nanos();
        RigState {
            header: Header {
                stamp: self.stamp(sim_ns),
                frame_id: "rig".into(),
            },
            sim_time_s: sim_ns as f64 * 1e-9,
            lp_speed_rad_s: g.lp_speed,
            hp_speed_rad_s: g.hp_speed,
            lp_angle_rad: g.lp_angle.rem_euclid(TAU),
            hp_angle_rad: g.hp_angle.rem_euclid(TAU),
            speed_ratio: self.steps.sim().drive.ratio(),
            target_lp_speed_rad_s: self.steps.sim().drive.lp.target(),
            support_names: self
                .steps
                .sim()
                .rig()
                .config
                .supports
                .positions()
                .map(|p| p.name.to_string())
                .collect(),
            sfd_enabled: g.dampers_on.to_vec(),
            sfd_max_eccentricity: g.journal_peak_eccentricity.to_vec(),
            sfd_wall_contacts: g.wall_contacts.iter().sum(),
            lp_freq_hz: f.lp_hz,
            hp_freq_hz: f.hp_hz,
            real_time_factor: self.extras.real_time_factor,
            overruns: self.extras.overruns,
            refused_commands: self.extras.refused_commands,
        }
    }
}
