//! Channels, their sensors, and the assembly of their samples into blocks.
//!
//! A channel is fed the physical value at the integration steps and emits a
//! sample every `decimation` steps. The sensor between the two is a
//! [`SensorChain`]; the one here is the ideal sensor (the sample is the
//! physical value at the sampling instant). A realistic chain (sensitivity,
//! noise, band limits, anti-alias filter, quantization) implements the same
//! trait and asks for every step's value through
//! [`SensorChain::uses_every_step`].

use super::block::Block;
use super::stamp::SampleClock;
use super::AcquisitionError;
use crate::model::{coord, Rig, State, DOF};

/// What turns a channel's physical value into its samples.
pub trait SensorChain {
    /// Feed the physical value at one integration step. `sampling` is true
    /// at the sampling instants (every `decimation` steps, starting with the
    /// first step fed); the sensor returns its output sample exactly then.
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64>;

    /// Whether the values between sampling instants matter (a filter: yes).
    /// When no sensor of a set needs them, the caller may skip computing
    /// the physical values there, and `feed` is called at the sampling
    /// instants only.
    fn uses_every_step(&self) -> bool {
        true
    }

    /// Forget all internal state (after a simulation reset).
    fn reset(&mut self) {}
}

/// The ideal sensor: its sample is the physical value at the instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IdealSensor;

impl SensorChain for IdealSensor {
    #[inline]
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64> {
        sampling.then_some(physical)
    }

    fn uses_every_step(&self) -> bool {
        false
    }
}

/// A channel of the configured sensor chain (`sensors.kind`): ideal, or a
/// realistic accelerometer or displacement probe of [`crate::sensors`].
#[derive(Debug, Clone)]
pub enum Sensor {
    /// The sample is the physical value at the instant.
    Ideal,
    /// A realistic housing accelerometer (output m/s²).
    Accelerometer(crate::sensors::AccelerometerChannel),
    /// A realistic displacement probe (output m: gap + displacement).
    Probe(crate::sensors::ProbeChannel),
}

impl SensorChain for Sensor {
    #[inline]
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64> {
        use crate::sensors::Channel;
        match self {
            Sensor::Ideal => sampling.then_some(physical),
            Sensor::Accelerometer(c) => c.feed(physical, sampling),
            Sensor::Probe(c) => c.feed(physical, sampling),
        }
    }

    fn uses_every_step(&self) -> bool {
        !matches!(self, Sensor::Ideal)
    }

    fn reset(&mut self) {
        use crate::sensors::Channel;
        match self {
            Sensor::Ideal => {}
            Sensor::Accelerometer(c) => c.reset(),
            Sensor::Probe(c) => c.reset(),
        }
    }
}

/// Which physical quantity a channel set measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Displacement probes: both discs' centres and the three support
    /// points, x and y, m.
    Displacement,
    /// Accelerometers on the three bearing housings (support points), x
    /// and y, m/s², from the equations of motion.
    Acceleration,
}

/// Channel names of the displacement set, in data order.
pub const DISPLACEMENT_CHANNELS: [&str; 10] = [
    "lp_disc_x",
    "lp_disc_y",
    "hp_disc_x",
    "hp_disc_y",
    "lp_front_x",
    "lp_front_y",
    "lp_rear_x",
    "lp_rear_y",
    "hp_front_x",
    "hp_front_y",
];

/// Channel names of the acceleration set, in data order.
pub const ACCELERATION_CHANNELS: [&str; 6] = [
    "lp_front_x",
    "lp_front_y",
    "lp_rear_x",
    "lp_rear_y",
    "hp_front_x",
    "hp_front_y",
];

/// Most channels in any set.
pub const MAX_CHANNELS: usize = 10;

impl Quantity {
    /// The channels' names, in data order.
    pub fn channel_names(self) -> &'static [&'static str] {
        match self {
            Quantity::Displacement => &DISPLACEMENT_CHANNELS,
            Quantity::Acceleration => &ACCELERATION_CHANNELS,
        }
    }

    /// The SI unit shared by the channels.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Displacement => "m",
            Quantity::Acceleration => "m/s^2",
        }
    }

    /// The frame of the sensor set (the `frame_id` of its messages).
    pub fn frame_id(self) -> &'static str {
        match self {
            Quantity::Displacement => "displacement_probes",
            Quantity::Acceleration => "housing_accelerometers",
        }
    }

    /// The physical values of the channels, written to `out` (which must
    /// hold at least [`Self::channel_names`]`.len()` values): from the state
    /// for displacements, from the accelerations q̈ for accelerations.
    #[inline]
    pub fn physical_values(self, rig: &Rig, state: &State, accel: &[f64; DOF], out: &mut [f64]) {
        let q = &state[..DOF];
        match self {
            Quantity::Displacement => {
                out[0] = q[coord::X1];
                out[1] = q[coord::Y1];
                out[2] = q[coord::X2];
                out[3] = q[coord::Y2];
                for (i, sup) in rig.supports.iter().enumerate() {
                    let (x, y) = sup.point.of(q);
                    out[4 + 2 * i] = x;
                    out[5 + 2 * i] = y;
                }
            }
            Quantity::Acceleration => {
                for (i, sup) in rig.supports.iter().enumerate() {
                    let (ax, ay) = sup.point.of(accel);
                    out[2 * i] = ax;
                    out[2 * i + 1] = ay;
                }
            }
        }
    }
}

/// The channels of one sensor set, sampled together, with the block being
/// filled.
#[derive(Debug, Clone)]
pub struct ChannelSet<S: SensorChain = IdealSensor> {
    quantity: Quantity,
    sensors: Vec<S>,
    every_step: bool,
    decimation: u64,
    block_size: usize,
    clock: SampleClock,
    /// Channel-major block being filled: channel c's sample j at c·B + j.
    data: Vec<f64>,
    filled: usize,
    /// Index of the next sample this set will emit.
    next_sample: u64,
}

impl ChannelSet<IdealSensor> {
    /// A set of ideal sensors.
    pub fn ideal(
        quantity: Quantity,
        decimation: u64,
        block_size: usize,
        clock: SampleClock,
    ) -> Result<Self, AcquisitionError> {
        let n = quantity.channel_names().len();
        Self::with_sensors(
            quantity,
            vec![IdealSensor; n],
            decimation,
            block_size,
            clock,
        )
    }
}

impl<S: SensorChain> ChannelSet<S> {
    /// A set with one sensor per channel of `quantity`, sampling every
    /// `decimation` steps into blocks of `block_size` samples per channel.
    pub fn with_sensors(
        quantity: Quantity,
        sensors: Vec<S>,
        decimation: u64,
        block_size: usize,
        clock: SampleClock,
    ) -> Result<Self, AcquisitionError> {
        let channels = quantity.channel_names().len();
        if sensors.len() != channels {
            return Err(AcquisitionError::SensorCount {
                quantity,
                expected: channels,
                got: sensors.len(),
            });
        }
        if decimation == 0 {
            return Err(AcquisitionError::Decimation { decimation });
        }
        if block_size == 0 {
            return Err(AcquisitionError::BlockSize { block_size });
        }
        let every_step = sensors.iter().any(SensorChain::uses_every_step);
        Ok(Self {
            quantity,
            sensors,
            every_step,
            decimation,
            block_size,
            clock,
            data: vec![0.0; channels * block_size],
            filled: 0,
            next_sample: 0,
        })
    }

    /// The quantity measured.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.sensors.len()
    }

    /// Samples per channel per block.
    pub fn block_size(&self) -> usize {
        self.block_size
    }

    /// Integration steps per sample.
    pub fn decimation(&self) -> u64 {
        self.decimation
    }

    /// The exact sample clock.
    pub fn clock(&self) -> SampleClock {
        self.clock
    }

    /// Index of the next sample to be emitted.
    pub fn next_sample(&self) -> u64 {
        self.next_sample
    }

    /// Samples per channel already in the unfinished block.
    pub fn pending(&self) -> usize {
        self.filled
    }

    /// Whether the physical values of global step `step` are needed.
    #[inline]
    pub fn needs(&self, step: u64) -> bool {
        self.needs_at(step.is_multiple_of(self.decimation))
    }

    /// Whether the physical values of a step are needed, knowing whether it
    /// is a sampling instant.
    #[inline]
    pub fn needs_at(&self, sampling: bool) -> bool {
        self.every_step || sampling
    }

    /// Feed the physical values of global step `step` (one per channel, in
    /// channel order). Returns the block that this step completed, if any.
    /// A non-finite sample is refused (nothing of it is stored).
    #[inline]
    pub fn feed(&mut self, step: u64, values: &[f64]) -> Result<Option<Block>, AcquisitionError> {
        self.feed_at(step.is_multiple_of(self.decimation), values)
    }

    /// [`Self::feed`] for a caller that tracks the sampling instants itself
    /// (every `decimation` steps from the run's step 0).
    #[inline]
    pub fn feed_at(
        &mut self,
        sampling: bool,
        values: &[f64],
    ) -> Result<Option<Block>, AcquisitionError> {
        let n = self.sensors.len();
        let mut out = [0.0; MAX_CHANNELS];
        let mut emitted = false;
        for (c, sensor) in self.sensors.iter_mut().enumerate() {
            if let Some(v) = sensor.feed(values[c], sampling) {
                out[c] = v;
                emitted = true;
            }
        }
        if !emitted {
            return Ok(None);
        }
        if let Some(c) = out[..n].iter().position(|v| !v.is_finite()) {
            return Err(AcquisitionError::NonFinite {
                quantity: self.quantity,
                channel: self.quantity.channel_names()[c],
                sample: self.next_sample,
                value: out[c],
            });
        }
        let j = self.filled;
        for (c, &v) in out[..n].iter().enumerate() {
            self.data[c * self.block_size + j] = v;
        }
        self.filled += 1;
        self.next_sample += 1;
        if self.filled < self.block_size {
            return Ok(None);
        }
        self.filled = 0;
        let first_sample = self.next_sample - self.block_size as u64;
        let data = std::mem::replace(&mut self.data, vec![0.0; n * self.block_size]);
        Ok(Some(Block {
            quantity: self.quantity,
            first_sample,
            samples_per_channel: self.block_size,
            clock: self.clock,
            data,
        }))
    }

    /// Drop the unfinished block and continue with sample `next_sample`
    /// (which must be a block boundary for blocks to stay aligned); the
    /// sensors forget their state.
    pub fn restart_at(&mut self, next_sample: u64) {
        self.filled = 0;
        self.next_sample = next_sample;
        for s in &mut self.sensors {
            s.reset();
        }
    }
}
