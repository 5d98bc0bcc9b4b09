//! A finished block of samples of one channel set.

use std::sync::Arc;

use crate::channels::{channel_named, ChannelSpec};
use crate::clock::SampleClock;
use crate::sets::SensorSet;

/// `samples_per_channel` consecutive samples of every channel of a set,
/// channel-major: sample j of channel c is `data[c * samples_per_channel + j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The set (its unit, frame and topic follow from it).
    pub set: &'static SensorSet,
    /// Its channels, in data order.
    pub channels: Arc<[ChannelSpec]>,
    /// Index of the block's first sample since the start of the run.
    pub first_sample: u64,
    /// Samples per channel.
    pub samples_per_channel: usize,
    /// The exact sample clock.
    pub clock: SampleClock,
    /// The samples, channel-major.
    pub data: Vec<f64>,
}

impl Block {
    /// Channel names, in data order.
    pub fn channel_names(&self) -> Vec<&str> {
        self.channels.iter().map(|c| c.name.as_str()).collect()
    }

    /// Unit of every channel.
    pub fn unit(&self) -> &'static str {
        self.set.unit
    }

    /// Index of the sample after the block's last one (the next block's
    /// first sample when nothing is lost).
    pub fn end_sample(&self) -> u64 {
        self.first_sample + self.samples_per_channel as u64
    }

    /// Time of the first sample since the start of the run, ns (exact:
    /// first_sample / rate, rounded once).
    pub fn start_nanos(&self) -> u128 {
        self.clock.nanos_of(self.first_sample)
    }

    /// The samples of channel `c` (empty when there is no such channel).
    pub fn channel(&self, c: usize) -> &[f64] {
        let n = self.samples_per_channel;
        self.data.get(c * n..(c + 1) * n).unwrap_or(&[])
    }

    /// The samples of the channel named `name`, if the set has it.
    pub fn channel_by_name(&self, name: &str) -> Option<&[f64]> {
        let c = channel_named(&self.channels, name)?;
        Some(self.channel(c.data_index))
    }
}
