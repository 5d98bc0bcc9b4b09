//! Data acquisition on the simulated rig, with no ROS in it: the sensor
//! channel sets, their sample blocks with exact contiguous timestamps, and
//! the validation of the commands a peer may send.
//!
//! - Displacement probes ([`Quantity::Displacement`]): both discs' centres
//!   and the three support points, x and y, m.
//! - Housing accelerometers ([`Quantity::Acceleration`]): the three support
//!   points' x and y accelerations, m/s², from the equations of motion at
//!   the sample instant (`Observation::accel` through `ShaftPoint::of`).
//!
//! Timing: the integration steps are counted on a global timeline from 0 at
//! the start of the run. Sample k is taken at step k·D (D = decimation =
//! step rate / sample rate), i.e. at exactly k / sample_rate seconds, and
//! block b holds samples b·B … b·B + B − 1 (B = block size). Nothing in
//! the timeline is floating point, so blocks are contiguous for any run
//! length: no gap, overlap or duplicate. After a simulation reset the
//! timeline resumes at the next block boundary (the unfinished block is
//! dropped, never published).

mod amplitude;
mod block;
mod channels;
mod command;
mod stamp;

pub use amplitude::{AmplitudeMeter, Amplitudes};
pub use block::Block;
pub use channels::{
    ChannelSet, IdealSensor, Quantity, SensorChain, ACCELERATION_CHANNELS, DISPLACEMENT_CHANNELS,
    MAX_CHANNELS,
};
pub use command::{CommandError, DefectChange, SfdSwitch, SpeedCommand};
pub use stamp::{split_nanos, SampleClock, NANOS_PER_SEC};

use crate::config::RigConfig;
use crate::model::DOF;
use crate::sim::{SimError, Simulation};

/// A problem of the acquisition set-up or of a sample.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum AcquisitionError {
    /// The step rate is not a whole multiple of the sample rate.
    #[error(
        "acquisition.sample_rate_hz = {sample_rate_hz} Hz does not divide the step rate 1/solver.time_step = {step_rate_hz} Hz"
    )]
    Rate {
        /// The sample rate asked for.
        sample_rate_hz: f64,
        /// 1 / time step.
        step_rate_hz: f64,
    },
    /// Zero steps per sample.
    #[error("decimation = {decimation}: must be at least 1 step per sample")]
    Decimation {
        /// The decimation asked for.
        decimation: u64,
    },
    /// Zero samples per block.
    #[error("acquisition.block_size = {block_size}: must be at least 1")]
    BlockSize {
        /// The block size asked for.
        block_size: usize,
    },
    /// A set built with the wrong number of sensors.
    #[error("{quantity:?}: {got} sensors given for {expected} channels")]
    SensorCount {
        /// The set.
        quantity: Quantity,
        /// Its channel count.
        expected: usize,
        /// Sensors given.
        got: usize,
    },
    /// A sample came out NaN or infinite; it is never published.
    #[error("{quantity:?} channel {channel}: sample {sample} = {value} is not finite")]
    NonFinite {
        /// The set.
        quantity: Quantity,
        /// The channel.
        channel: &'static str,
        /// The sample index.
        sample: u64,
        /// The value.
        value: f64,
    },
    /// The simulation blew up.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// Both sensor sets on one simulation, driven step by step.
#[derive(Debug, Clone)]
pub struct Acquisition<S: SensorChain = IdealSensor> {
    /// Displacement probes.
    pub displacement: ChannelSet<S>,
    /// Housing accelerometers.
    pub acceleration: ChannelSet<S>,
    /// Global step index of the simulation's current state.
    step: u64,
    /// Offset of the current simulation's step 0 on the global timeline.
    step_offset: u64,
    /// Whether the current state has been fed to the sets.
    fed: bool,
    /// `step % decimation`, kept by counting.
    phase: u64,
    decimation: u64,
    step_clock: SampleClock,
}

/// Integration steps per sample for a configuration.
pub fn decimation(config: &RigConfig) -> Result<u64, AcquisitionError> {
    let a = &config.acquisition;
    let step_rate_hz = 1.0 / config.solver.time_step;
    let ratio = step_rate_hz / a.sample_rate_hz;
    let d = ratio.round();
    if !(d >= 1.0 && (ratio - d).abs() <= 1e-6 * ratio) {
        return Err(AcquisitionError::Rate {
            sample_rate_hz: a.sample_rate_hz,
            step_rate_hz,
        });
    }
    // d is a whole number ≥ 1 below 2^53.
    Ok(d as u64)
}

impl Acquisition<IdealSensor> {
    /// Ideal sensors at the configuration's sample rate and block size.
    pub fn new(config: &RigConfig) -> Result<Self, AcquisitionError> {
        let a = &config.acquisition;
        let bad_rate = || AcquisitionError::Rate {
            sample_rate_hz: a.sample_rate_hz,
            step_rate_hz: 1.0 / config.solver.time_step,
        };
        let d = decimation(config)?;
        let clock = SampleClock::new(a.sample_rate_hz).ok_or_else(bad_rate)?;
        let step_clock = SampleClock::new(a.sample_rate_hz * d as f64).ok_or_else(bad_rate)?;
        let block = a.block_size as usize;
        Ok(Self {
            displacement: ChannelSet::ideal(Quantity::Displacement, d, block, clock)?,
            acceleration: ChannelSet::ideal(Quantity::Acceleration, d, block, clock)?,
            step: 0,
            step_offset: 0,
            fed: false,
            phase: 0,
            decimation: d,
            step_clock,
        })
    }
}

impl<S: SensorChain> Acquisition<S> {
    /// Global index of the current step (0 at the start of the run).
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Integration steps per sample.
    pub fn decimation(&self) -> u64 {
        self.decimation
    }

    /// Steps per block.
    pub fn steps_per_block(&self) -> u64 {
        self.decimation * self.displacement.block_size() as u64
    }

    /// The exact clock of the integration steps (its rate is the step rate).
    pub fn step_clock(&self) -> SampleClock {
        self.step_clock
    }

    /// Simulated time of the current step since the start of the run, ns.
    pub fn time_nanos(&self) -> u128 {
        self.step_clock.nanos_of(self.step)
    }

    /// Simulated time of the current step since the start of the run, s.
    pub fn time_s(&self) -> f64 {
        self.time_nanos() as f64 * 1e-9
    }

    /// Offset of the current simulation's step 0 on the global timeline.
    pub fn step_offset(&self) -> u64 {
        self.step_offset
    }

    /// Feed the current state of `sim` to the sets that need it.
    fn feed(
        &mut self,
        sim: &Simulation,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        let step = self.step;
        let mut values = [0.0; MAX_CHANNELS];
        let no_accel = [0.0; DOF];
        if self.displacement.needs(step) {
            Quantity::Displacement.physical_values(&sim.rig, sim.state(), &no_accel, &mut values);
            if let Some(b) = self.displacement.feed(step, &values)? {
                sink(b);
            }
        }
        if self.acceleration.needs(step) {
            let obs = sim.observe();
            Quantity::Acceleration.physical_values(&sim.rig, &obs.state, &obs.accel, &mut values);
            if let Some(b) = self.acceleration.feed(step, &values)? {
                sink(b);
            }
        }
        self.fed = true;
        Ok(())
    }

    /// Take `steps` integration steps of `sim`, feeding every step to the
    /// sensor sets; each block that completes goes to `sink` at once. On an
    /// error (blow-up or non-finite sample) the unfinished blocks stay
    /// unpublished; call [`Self::restart`] with a fresh simulation.
    pub fn advance(
        &mut self,
        sim: &mut Simulation,
        steps: u64,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        if !self.fed {
            self.feed(sim, sink)?;
        }
        for _ in 0..steps {
            sim.step()?;
            self.step += 1;
            self.phase += 1;
            if self.phase == self.decimation {
                self.phase = 0;
            }
            self.fed = false;
            self.feed(sim, sink)?;
        }
        Ok(())
    }

    /// After a reset: drop the unfinished blocks and continue the timeline
    /// at the next block boundary after the current step, where the fresh
    /// simulation's step 0 will sit. Returns that global step.
    pub fn restart(&mut self) -> u64 {
        let per_block = self.steps_per_block();
        let next = (self.step / per_block + 1) * per_block;
        let next_sample = next / self.decimation;
        self.displacement.restart_at(next_sample);
        self.acceleration.restart_at(next_sample);
        self.step = next;
        self.step_offset = next;
        self.phase = 0;
        self.fed = false;
        next
    }
}
