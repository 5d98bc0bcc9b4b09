//! A channel set: its sensor chain and the block being filled.

use super::block::Block;
use super::AcquisitionError;
use crate::channels::{ChannelSpec, MAX_CHANNELS};
use crate::clock::SampleClock;
use crate::grid::SampleGrid;
use crate::sensors::in_lanes;
use crate::sensors::{Row, SensorChain};
use crate::sets::SensorSet;

/// Most steps a set keeps before running its chain over them at once
/// (by [`crate::acquisition::Acquisition::feed`]): 64 rows of 16 values, 8 KiB.
pub const CHUNK_ROWS: usize = 64;

/// The channels of one set, sampled together through their chain, with
/// the block being filled.
#[derive(Debug, Clone)]
pub struct ChannelSet {
    chain: SensorChain,
    decimation: u64,
    block_size: usize,
    clock: SampleClock,
    /// The samples of the block being filled, row by row (the first
    /// `filled`); transposed into the block's channel-major data when it
    /// completes, so that no zeroed buffer is made per block.
    staged: Vec<Row>,
    filled: usize,
    /// Index of the next sample this set will emit.
    next_sample: u64,
    /// The physical values of the steps read but not yet run through the
    /// chain (the first `rows_read`), at most [`CHUNK_ROWS`].
    rows: Vec<Row>,
    rows_read: usize,
    /// Which of them are sampling instants (indices into `rows`).
    sample_rows: Vec<u8>,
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

    /// Read the set's physical values at `obs` (a step it needs,
    /// [`Self::needs_at`]) and keep them; the chain runs over the kept
    /// steps at once when [`CHUNK_ROWS`] are kept or when this step
    /// completes a block, which then goes to `sink` (so a block is handed
    /// over at the same step as by [`Self::feed_at`]). The same samples,
    /// bit for bit, as step by step. A non-finite sample is found when its
    /// run goes through the chain, up to [`CHUNK_ROWS`] − 1 steps after it
    /// was read (the rest of that run is dropped with it; call
    /// [`Self::restart_at`] after an error); clip counts follow the runs.
    #[inline]
    pub(crate) fn feed_buffered(
        &mut self,
        sampling: bool,
        rig: &rotor_model::Rig,
        obs: &rotor_model::sim::Observation,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        let Some(row) = self.rows.get_mut(self.rows_read) else {
            unreachable!("a full run of rows is processed at once")
        };
        self.chain.read(rig, obs, row);
        self.keep_row(sampling, sink)
    }

    /// Count the row just written as read; run the chain over the rows if
    /// they are full or complete a block.
    #[inline]
    fn keep_row(
        &mut self,
        sampling: bool,
        sink: &mut impl FnMut(Block),
    ) -> Result<(), AcquisitionError> {
        if sampling {
            self.sample_rows.push(self.rows_read as u8);
        }
        self.rows_read += 1;
        let completes = sampling && self.filled + self.sample_rows.len() == self.block_size;
        if completes || self.rows_read == CHUNK_ROWS {
            self.run_rows(sink)?;
        }
        Ok(())
    }

    /// Run the chain over the rows read and store their samples; a block
    /// they complete goes to `sink`.
    fn run_rows(&mut self, sink: &mut impl FnMut(Block)) -> Result<(), AcquisitionError> {
        let n = self.channels();
        let read = std::mem::take(&mut self.rows_read);
        let samples = self.sample_rows.len();
        self.chain
            .feed_rows(&mut self.rows[..read], &self.sample_rows);
        self.sample_rows.clear();
        // A run ends at the latest with the sample that completes a block
        // (keep_row), so its samples fit the block being filled.
        let good = first_non_finite(&self.rows[..samples], n);
        let at = self.filled;
        let Some(staged) = self.staged.get_mut(at..at + good) else {
            unreachable!("a run of samples ends at the block's end")
        };
        staged.copy_from_slice(&self.rows[..good]);
        self.filled += good;
        self.next_sample += good as u64;
        if good < samples {
            return Err(self.non_finite(&self.rows[good][..n]));
        }
        if self.filled == self.block_size {
            sink(self.finish_block());
        }
        Ok(())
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
        Ok(Self {
            chain,
            decimation: grid.decimation(),
            block_size,
            clock: grid.sample_clock(),
            staged: vec![[0.0; MAX_CHANNELS]; block_size],
            filled: 0,
            next_sample: 0,
            rows: vec![[0.0; MAX_CHANNELS]; CHUNK_ROWS],
            rows_read: 0,
            sample_rows: Vec::with_capacity(CHUNK_ROWS),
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
        self.next_sample + self.sample_rows.len() as u64
    }

    /// Samples per channel already in the unfinished block (those read but
    /// not yet through the chain included).
    pub fn pending(&self) -> usize {
        self.filled + self.sample_rows.len()
    }

    /// Samples of channel `channel` clipped so far (up to the last run of
    /// rows through the chain).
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
        let Some(row) = self.rows.get_mut(self.rows_read) else {
            unreachable!("a full run of rows is processed at once")
        };
        row[..n].copy_from_slice(&values[..n]);
        if sampling {
            self.sample_rows.push(self.rows_read as u8);
        }
        self.rows_read += 1;
        // At once: a non-finite sample is refused in this call.
        let mut done = None;
        self.run_rows(&mut |b| done = Some(b))?;
        Ok(done)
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
        let n = self.channels();
        let mut data = Vec::with_capacity(n * self.block_size);
        for c in 0..n {
            data.extend(self.staged.iter().map(|row| row[c]));
        }
        Block {
            set: self.set(),
            channels: self.chain.channel_specs().clone(),
            first_sample,
            samples_per_channel: self.block_size,
            clock: self.clock,
            data,
        }
    }

    /// Drop the unfinished block and continue with sample `next_sample`
    /// (which must be a block boundary for blocks to stay aligned); the
    /// chain returns to rest.
    pub fn restart_at(&mut self, next_sample: u64) {
        self.filled = 0;
        self.rows_read = 0;
        self.sample_rows.clear();
        self.next_sample = next_sample;
        self.chain.reset();
    }
}

/// How many of `rows` come before the first whose first `channels` values
/// are not all finite (`rows.len()` if none is). The unused values of a
/// row are 0, so whole rows (the channels rounded up to four lanes) are
/// checked first, in a loop that vectorises: v − v is 0 for a finite v and
/// NaN otherwise, and a NaN stays in a sum.
#[inline]
fn first_non_finite(rows: &[Row], channels: usize) -> usize {
    let mut all_finite = true;
    in_lanes!(channels, |L| all_finite = all_finite_in::<L>(rows));
    if all_finite {
        return rows.len();
    }
    rows.iter()
        .position(|r| !r[..channels].iter().all(|v| v.is_finite()))
        .unwrap_or(rows.len())
}

/// Whether the first `L` values of every row of `rows` are finite.
#[inline(always)]
#[allow(clippy::eq_op, reason = "v - v is the test: 0 if finite, NaN if not")]
fn all_finite_in<const L: usize>(rows: &[Row]) -> bool {
    let mut sums = [0.0; L];
    for r in rows {
        let Some(r) = r.first_chunk::<L>() else {
            unreachable!("at most MAX_CHANNELS lanes")
        };
        for (s, v) in sums.iter_mut().zip(r) {
            *s += v - v;
        }
    }
    sums.iter().all(|s| *s == 0.0)
}
