//! A channel set: its sensor chain and the block being filled.

use super::block::Block;
use super::AcquisitionError;
use crate::channels::{ChannelSpec, MAX_CHANNELS};
use crate::clock::SampleClock;
use crate::grid::SampleGrid;
use crate::sensors::SensorChain;
use crate::sets::SensorSet;

/// The channels of one set, sampled together through their chain, with
/// the block being filled.
#[derive(Debug, Clone)]
pub struct ChannelSet {
    chain: SensorChain,
    decimation: u64,
    block_size: usize,
    clock: SampleClock,
    /// Channel-major block being filled: channel c's sample j at c·B + j.
    data: Vec<f64>,
    filled: usize,
    /// Index of the next sample this set will emit.
    next_sample: u64,
}

impl ChannelSet {
    /// The set's physical values at `obs` through the chain's front
    /// ([`SensorChain::read`]).
    #[inline]
    pub fn read(
        &mut self,
        rig: &rotor_model::Rig,
        obs: &rotor_model::sim::Observation,
        values: &mut [f64],
    ) {
        self.chain.read(rig, obs, values);
    }

    /// The set of `chain` on `grid`, in blocks of `block_size` samples per
    /// channel.
    pub fn new(
        chain: SensorChain,
        grid: &SampleGrid,
        block_size: usize,
    ) -> Result<Self, AcquisitionError> {
        if block_size == 0 {
            return Err(AcquisitionError::BlockSize { block_size });
        }
        let channels = chain.channels();
        Ok(Self {
            chain,
            decimation: grid.decimation(),
            block_size,
            clock: grid.sample_clock(),
            data: vec![0.0; channels * block_size],
            filled: 0,
            next_sample: 0,
        })
    }

    /// A set of ideal sensors on `channels` (the samples are the physical
    /// values).
    pub fn ideal(
        set: &'static SensorSet,
        channels: Vec<ChannelSpec>,
        grid: &SampleGrid,
        block_size: usize,
    ) -> Result<Self, AcquisitionError> {
        Self::new(SensorChain::ideal(set, channels), grid, block_size)
    }

    /// The set measured.
    pub fn set(&self) -> &'static SensorSet {
        self.chain.set()
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.chain.channels()
    }

    /// The sensor chain.
    pub fn chain(&self) -> &SensorChain {
        &self.chain
    }

    /// Samples per channel per block.
    pub fn block_size(&self) -> usize {
        self.block_size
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

    /// Samples of channel `channel` clipped so far.
    pub fn clipped(&self, channel: usize) -> u64 {
        self.chain.clipped(channel)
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
        sampling || self.chain.uses_every_step()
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
        let n = self.channels();
        let mut samples = [0.0; MAX_CHANNELS];
        samples[..n].copy_from_slice(&values[..n]);
        self.feed_in_place(sampling, &mut samples)
    }

    /// [`Self::feed_at`] on values the chain may overwrite.
    #[inline]
    pub(crate) fn feed_in_place(
        &mut self,
        sampling: bool,
        values: &mut [f64; MAX_CHANNELS],
    ) -> Result<Option<Block>, AcquisitionError> {
        let n = self.channels();
        self.chain.feed(&mut values[..n], sampling);
        if !sampling {
            return Ok(None);
        }
        let samples = &values[..n];
        if !samples.iter().all(|v| v.is_finite()) {
            return Err(self.non_finite(samples));
        }
        let (b, j) = (self.block_size, self.filled);
        for (c, &v) in samples.iter().enumerate() {
            self.data[c * b + j] = v;
        }
        self.filled += 1;
        self.next_sample += 1;
        if self.filled < self.block_size {
            return Ok(None);
        }
        Ok(Some(self.finish_block()))
    }

    /// The error of the first non-finite sample of `samples`.
    #[cold]
    fn non_finite(&self, samples: &[f64]) -> AcquisitionError {
        let c = samples.iter().position(|v| !v.is_finite()).unwrap_or(0);
        AcquisitionError::NonFinite {
            set: self.set().name,
            channel: self.chain.channel_specs()[c].name.clone(),
            sample: self.next_sample,
            value: samples[c],
        }
    }

    /// Hand over the full block and start the next.
    fn finish_block(&mut self) -> Block {
        self.filled = 0;
        let first_sample = self.next_sample - self.block_size as u64;
        let fresh = vec![0.0; self.data.len()];
        Block {
            set: self.set(),
            channels: self.chain.channel_specs().clone(),
            first_sample,
            samples_per_channel: self.block_size,
            clock: self.clock,
            data: std::mem::replace(&mut self.data, fresh),
        }
    }

    /// Drop the unfinished block and continue with sample `next_sample`
    /// (which must be a block boundary for blocks to stay aligned); the
    /// chain returns to rest.
    pub fn restart_at(&mut self, next_sample: u64) {
        self.filled = 0;
        self.next_sample = next_sample;
        self.chain.reset();
    }
}
