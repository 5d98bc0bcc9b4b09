//! Data acquisition on the simulated rig, with no ROS in it: the sensor
//! channel sets and their sample blocks with exact contiguous timestamps.
//! It is fed observations ([`Acquisition::feed`]) and steps nothing.
//!
//! One channel set per row of the set table ([`SensorSet::ALL`]), each on
//! the rig's supports:
//!
//! - displacement probes: both discs' centres and every support point, x
//!   and y, m;
//! - housing accelerometers: every support point's x and y accelerations,
//!   m/s², from the equations of motion at the sample instant
//!   (`Observation::accel` through `ShaftPoint::of`);
//! - keyphasors: a once-per-revolution pulse per rotor
//!   ([`crate::sensors::keyphasor`]).
//!
//! Timing: the integration steps are counted on a global timeline from 0 at
//! the start of the run. Sample k is taken at step k·D (D = decimation =
//! step rate / sample rate), i.e. at exactly k / sample_rate seconds, and
//! block b holds samples b·B … b·B + B − 1 (B = block size). Nothing in
//! the timeline is floating point, so blocks are contiguous for any run
//! length: no gap, overlap or duplicate. After a simulation reset the
//! timeline resumes at the next block boundary (the unfinished block is
//! dropped, never published).

mod block;
mod set;

pub use block::Block;
pub use set::{ChannelSet, CHUNK_ROWS};

use crate::clock::SampleClock;
use crate::config::{AcquisitionConfig, SensorConfigError, SensorsConfig};
use crate::grid::{GridError, SampleGrid};
use crate::sensors::configured_chains;
use crate::sensors::SensorChain;
use crate::sets::SensorSet;
use rotor_model::config::RigConfig;
use rotor_model::sim::Observation;
use rotor_model::Rig;

/// A problem of the acquisition set-up or of a sample.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AcquisitionError {
    /// No sample grid: the step rate is not a whole multiple of the sample
    /// rate, or one of them is not a usable number.
    #[error("acquisition: {0}")]
    Grid(#[from] GridError),
    /// Zero samples per block.
    #[error("acquisition.block_size = {block_size}: must be at least 1")]
    BlockSize {
        /// The block size asked for.
        block_size: usize,
    },
    /// A broken rule of the `sensors` section.
    #[error(transparent)]
    Sensors(#[from] SensorConfigError),
    /// A sample came out NaN or infinite; it is never published.
    #[error("{set} channel {channel}: sample {sample} = {value} is not finite")]
    NonFinite {
        /// The set.
        set: &'static str,
        /// The channel.
        channel: String,
        /// The sample index.
        sample: u64,
        /// The value.
        value: f64,
    },
}

/// Every sensor set on one simulation, driven step by step.
#[derive(Debug, Clone)]
pub struct Acquisition {
    /// One per row of [`SensorSet::ALL`], in its order.
    sets: Vec<ChannelSet>,
    grid: SampleGrid,
    block_size: usize,
    /// Global step index of the simulation's current state.
    step: u64,
    /// `step % decimation`, kept by counting.
    phase: u64,
}

impl Acquisition {
    /// The sets of the configuration's `sensors` section on `rig`'s
    /// supports, on the grid of `time_step` and `acquisition`: each set's
    /// own chain ([`SensorSet::chain`]; with `sensors.kind: ideal` every
    /// displacement and acceleration sample is the physical value at the
    /// instant), each channel's noise on the stream of its place
    /// ([`crate::channels`]).
    pub fn from_config(
        time_step: f64,
        acquisition: &AcquisitionConfig,
        sensors: &SensorsConfig,
        rig: &RigConfig,
    ) -> Result<Self, AcquisitionError> {
        let (grid, chains) = configured_chains(time_step, acquisition, sensors, rig)?;
        Self::with_chains(grid, acquisition.block_size as usize, chains)
    }

    /// Ideal sensors on `rig` at the configuration's sample rate and block
    /// size (the keyphasors as ever, without jitter).
    pub fn ideal(
        time_step: f64,
        acquisition: &AcquisitionConfig,
        rig: &RigConfig,
    ) -> Result<Self, AcquisitionError> {
        let ideal = SensorsConfig {
            kind: crate::config::SensorKind::Ideal,
            ..SensorsConfig::default()
        };
        Self::from_config(time_step, acquisition, &ideal, rig)
    }

    /// The sets of the chains given (one per set of [`SensorSet::ALL`], in
    /// its order: the session finds a block's topic and message by it), on
    /// `grid`, in blocks of `block_size` samples per channel.
    pub fn with_chains(
        grid: SampleGrid,
        block_size: usize,
        chains: Vec<SensorChain>,
    ) -> Result<Self, AcquisitionError> {
        Ok(Self {
            sets: chains
                .into_iter()
                .map(|c| ChannelSet::new(c, &grid, block_size))
                .collect::<Result<_, _>>()?,
            grid,
            block_size,
            step: 0,
            phase: 0,
        })
    }

    /// The sets, in table order.
    pub fn sets(&self) -> &[ChannelSet] {
        &self.sets
    }

    /// The channel set of `set`, if the acquisition has it.
    pub fn set(&self, set: &SensorSet) -> Option<&ChannelSet> {
        self.sets.iter().find(|s| s.set() == set)
    }

    /// The sample grid.
    pub fn grid(&self) -> SampleGrid {
        self.grid
    }

    /// Global index of the current step (0 at the start of the run).
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Integration steps per sample.
    pub fn decimation(&self) -> u64 {
        self.grid.decimation()
    }

    /// Steps per block.
    pub fn steps_per_block(&self) -> u64 {
        self.grid.decimation() * self.block_size as u64
    }

    /// The exact clock of the integration steps (its rate is the step rate).
    pub fn step_clock(&self) -> SampleClock {
        self.grid.step_clock()
    }

    /// Simulated time of the current step since the start of the run, ns.
    pub fn time_nanos(&self) -> u128 {
        self.grid.step_clock().nanos_of(self.step)
    }

    /// Simulated time of the current step since the start of the run, s.
    pub fn time_s(&self) -> f64 {
        self.time_nanos() as f64 * 1e-9
    }

    /// Feed the instant `obs` of the present step boundary (global step
    /// [`Self::step`]) to the sets that need it, and move on to the next
    /// boundary; each block that completes goes to `sink` at once.
    ///
    /// The caller (the session's step loop) feeds boundary n after step
    /// n + 1 has run, from `Simulation::last_step_start` (RK4's first
    /// stage), so accelerations cost no extra evaluation of the equations
    /// of motion. Each set reads its values at once and runs its chain over
    /// runs of up to [`CHUNK_ROWS`] steps ([`ChannelSet`]: the same
    /// samples, and each block handed over at the step that completes it).
    /// On an error (a non-finite sample, found when its run goes through
    /// the chain, up to [`CHUNK_ROWS`] − 1 steps later) the unfinished blocks stay
    /// unpublished; call [`Self::restart`] after a reset.
    #[inline]
    pub fn feed(
        &mut self,
        rig: &Rig,
        obs: &Observation,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        let sampling = self.phase == 0;
        for set in &mut self.sets {
            feed_set(set, sampling, rig, obs, sink)?;
        }
        self.step += 1;
        self.phase += 1;
        if self.phase == self.grid.decimation() {
            self.phase = 0;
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
        let next_sample = next / self.grid.decimation();
        for set in &mut self.sets {
            set.restart_at(next_sample);
        }
        self.step = next;
        self.phase = 0;
        next
    }
}

/// Feed `obs` to `set` if it needs this step.
#[inline(always)]
fn feed_set(
    set: &mut ChannelSet,
    sampling: bool,
    rig: &Rig,
    obs: &Observation,
    sink: &mut impl FnMut(Block),
) -> Result<(), AcquisitionError> {
    if set.needs_at(sampling) {
        set.feed_buffered(sampling, rig, obs, sink)?;
    }
    Ok(())
}
