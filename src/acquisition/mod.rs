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
    ChannelSet, IdealSensor, Quantity, Sensor, SensorChain, ACCELERATION_CHANNELS,
    DISPLACEMENT_CHANNELS, MAX_CHANNELS,
};
pub use command::{CommandError, DefectChange, SfdSwitch, SpeedCommand};
pub use stamp::{split_nanos, SampleClock, NANOS_PER_SEC};

use crate::config::RigConfig;
use crate::sim::{Observation, SimError, Simulation};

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
            phase: 0,
            decimation: d,
            step_clock,
        })
    }
}

impl Acquisition<Sensor> {
    /// The sensors of the configuration's `sensors` section: with
    /// `sensors.kind: ideal` every sample is the physical value at the
    /// instant (the same data as [`Acquisition::new`]); with `realistic`
    /// the housing accelerometers are [`crate::sensors::AccelerometerChannel`]s
    /// and all ten displacement channels are
    /// [`crate::sensors::ProbeChannel`]s (output gap + displacement, m).
    ///
    /// Noise streams of `sensors.seed`: the support accelerometers and
    /// probes use [`crate::sensors::channel_index`] (as
    /// [`crate::sensors::SensorBank`]); the disc probes use streams
    /// 12 + 2·disc + axis (LP disc 12, 13; HP disc 14, 15).
    pub fn from_config(config: &RigConfig) -> Result<Self, AcquisitionError> {
        use crate::sensors::{
            channel_index, AccelerometerChannel, ProbeChannel, Quantity as SQ, SensorKind, Timing,
        };
        let ideal = Acquisition::new(config)?;
        let s = &config.sensors;
        let d = ideal.decimation;
        let block = config.acquisition.block_size as usize;
        let clock = ideal.displacement.clock();
        let (disp, acc): (Vec<Sensor>, Vec<Sensor>) = match s.kind {
            SensorKind::Ideal => (
                vec![Sensor::Ideal; DISPLACEMENT_CHANNELS.len()],
                vec![Sensor::Ideal; ACCELERATION_CHANNELS.len()],
            ),
            SensorKind::Realistic => {
                let timing =
                    Timing::new(config.solver.time_step, config.acquisition.sample_rate_hz);
                let probe = |stream: u64| {
                    Sensor::Probe(ProbeChannel::new(
                        &s.probes,
                        &s.anti_alias,
                        timing,
                        s.seed,
                        stream,
                    ))
                };
                let mut disp = Vec::with_capacity(DISPLACEMENT_CHANNELS.len());
                for disc in 0..2_u64 {
                    for axis in 0..2_u64 {
                        disp.push(probe(12 + 2 * disc + axis));
                    }
                }
                let mut acc = Vec::with_capacity(ACCELERATION_CHANNELS.len());
                for support in 0..3 {
                    for axis in 0..2 {
                        disp.push(probe(channel_index(SQ::Displacement, support, axis)));
                        acc.push(Sensor::Accelerometer(AccelerometerChannel::new(
                            &s.accelerometers,
                            &s.anti_alias,
                            timing,
                            s.seed,
                            channel_index(SQ::Acceleration, support, axis),
                        )));
                    }
                }
                (disp, acc)
            }
        };
        Ok(Acquisition {
            displacement: ChannelSet::with_sensors(Quantity::Displacement, disp, d, block, clock)?,
            acceleration: ChannelSet::with_sensors(Quantity::Acceleration, acc, d, block, clock)?,
            step: 0,
            phase: 0,
            decimation: d,
            step_clock: ideal.step_clock,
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

    /// Feed the instant `obs` (global step `self.step`) to the sets that
    /// need it.
    #[inline]
    fn feed(
        &mut self,
        rig: &crate::model::Rig,
        obs: &Observation,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        let sampling = self.phase == 0;
        let mut values = [0.0; MAX_CHANNELS];
        if self.displacement.needs_at(sampling) {
            Quantity::Displacement.physical_values(rig, &obs.state, &obs.accel, &mut values);
            if let Some(b) = self.displacement.feed_at(sampling, &values)? {
                sink(b);
            }
        }
        if self.acceleration.needs_at(sampling) {
            Quantity::Acceleration.physical_values(rig, &obs.state, &obs.accel, &mut values);
            if let Some(b) = self.acceleration.feed_at(sampling, &values)? {
                sink(b);
            }
        }
        Ok(())
    }

    /// Take `steps` integration steps of `sim`, feeding every step boundary
    /// to the sensor sets; each block that completes goes to `sink` at once.
    ///
    /// The run covers the half-open interval [t0, t1) of step boundaries:
    /// boundary n is fed after step n + 1 has run, from
    /// [`Simulation::last_step_start`] (RK4's first stage), so that
    /// accelerations cost no extra evaluation of the equations of motion.
    /// The boundary at t1 is fed by the next call. On an error (blow-up or
    /// non-finite sample) the unfinished blocks stay unpublished; call
    /// [`Self::restart`] with a fresh simulation.
    pub fn advance(
        &mut self,
        sim: &mut Simulation,
        steps: u64,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        self.advance_with(sim, steps, sink, &mut |_: &mut Simulation| {})
    }

    /// [`Self::advance`], calling `before_step` on the simulation before
    /// each step (a scenario applying the commands due at that step).
    #[inline]
    pub fn advance_with(
        &mut self,
        sim: &mut Simulation,
        steps: u64,
        sink: &mut impl FnMut(Block),
        before_step: &mut impl FnMut(&mut Simulation),
    ) -> Result<(), AcquisitionError> {
        for _ in 0..steps {
            before_step(sim);
            sim.step()?;
            self.feed(&sim.rig, sim.last_step_start(), sink)?;
            self.step += 1;
            self.phase += 1;
            if self.phase == self.decimation {
                self.phase = 0;
            }
        }
        Ok(())
    }

    /// After a reset: drop the unfinished blocks and continue the timeline
    /// at the first block boundary at or after the current step, where the fresh
    /// simulation's step 0 will sit. Returns that global step.
    pub fn restart(&mut self) -> u64 {
        let per_block = self.steps_per_block();
        // On a boundary no block has begun: nothing is dropped, no gap.
        let next = self.step.div_ceil(per_block) * per_block;
        let next_sample = next / self.decimation;
        self.displacement.restart_at(next_sample);
        self.acceleration.restart_at(next_sample);
        self.step = next;
        self.phase = 0;
        next
    }
}
