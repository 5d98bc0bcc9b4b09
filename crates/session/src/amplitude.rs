//! Running vibration amplitude of the discs (PHYSICS.md §5):
//! A = √(mean((x − x̄)² + (y − ȳ)²)) over the samples seen since the last
//! reading, for the live status line and diagnostics.

use rotor_analysis::rms::OrbitSums;
use rotor_measurement::channels::{channel_at, displacement_channels, Axis, Disc, Location};
use rotor_measurement::{Block, SensorSet};

/// Amplitudes of the LP and HP discs from displacement blocks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AmplitudeMeter {
    /// LP disc, HP disc.
    discs: [OrbitSums; 2],
}

/// One reading of the meter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Amplitudes {
    /// LP disc amplitude, m.
    pub lp: f64,
    /// HP disc amplitude, m.
    pub hp: f64,
    /// Samples per channel it is based on.
    pub samples: u64,
}

impl AmplitudeMeter {
    /// Add a displacement block (other blocks are ignored).
    pub fn add_block(&mut self, block: &Block) {
        self.add_samples(block.set, block.samples_per_channel, &block.data);
    }

    /// Add the samples of a block of `set` laid out as [`Block::data`]
    /// (channel-major, `samples_per_channel` each), e.g. a message's data
    /// (other sets than the displacement probes are ignored).
    pub fn add_samples(&mut self, set: &SensorSet, samples_per_channel: usize, data: &[f64]) {
        if set != SensorSet::DISPLACEMENT {
            return;
        }
        // The disc probes lead the set whatever the supports.
        let discs = displacement_channels(&[]);
        let n = samples_per_channel;
        let channel = |disc, axis| {
            let c = channel_at(&discs, Location::Disc(disc), Some(axis))?;
            data.get(c.data_index * n..(c.data_index + 1) * n)
        };
        for (sums, disc) in self.discs.iter_mut().zip([Disc::Lp, Disc::Hp]) {
            if let (Some(x), Some(y)) = (channel(disc, Axis::X), channel(disc, Axis::Y)) {
                sums.add_slices(x, y);
            }
        }
    }

    /// The amplitudes since the last reading (`None` before any sample),
    /// and start afresh.
    pub fn take(&mut self) -> Option<Amplitudes> {
        let [lp, hp] = std::mem::take(&mut self.discs);
        Some(Amplitudes {
            lp: lp.rms()?,
            hp: hp.rms()?,
            samples: lp.len(),
        })
    }

    /// Both meters' sums combined (for a second reader with its own period).
    pub fn merge(&mut self, other: &AmplitudeMeter) {
        for (a, b) in self.discs.iter_mut().zip(&other.discs) {
            a.merge(b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotor_measurement::grid::SampleGrid;
    use rotor_measurement::ChannelSet;

    fn orbit_blocks(samples: u64, block: usize, orbit: impl Fn(u64) -> [f64; 4]) -> Vec<Block> {
        let grid = SampleGrid::new(1e-3, 1000.0).unwrap();
        let three: Vec<_> = ["lp_front", "lp_rear", "hp_front"]
            .iter()
            .map(|n| rotor_model::positions::position(n).unwrap())
            .collect();
        let channels = displacement_channels(&three);
        let mut set = ChannelSet::ideal(SensorSet::DISPLACEMENT, channels, &grid, block).unwrap();
        let mut blocks = Vec::new();
        for k in 0..samples {
            let mut v = [0.0; 10];
            v[..4].copy_from_slice(&orbit(k));
            if let Some(b) = set.feed(k, &v).unwrap() {
                blocks.push(b);
            }
        }
        blocks
    }

    #[test]
    fn amplitude_of_a_circular_orbit() {
        let blocks = orbit_blocks(1000, 1000, |k| {
            let ph = std::f64::consts::TAU * 50.0 * k as f64 / 1000.0;
            [
                1e-3 + 2e-6 * ph.cos(),
                -5e-3 + 2e-6 * ph.sin(),
                1e-6 * ph.cos(),
                0.0,
            ]
        });
        let mut m = AmplitudeMeter::default();
        m.add_block(&blocks[0]);
        let a = m.take().unwrap();
        assert!((a.lp - 2e-6).abs() < 1e-12, "{}", a.lp);
        assert!((a.hp - 1e-6 / 2f64.sqrt()).abs() < 1e-12, "{}", a.hp);
        assert!(m.take().is_none());
    }

    #[test]
    fn amplitude_meters_merge_like_one() {
        let blocks = orbit_blocks(300, 100, |k| {
            let ph = 0.37 * k as f64;
            [
                3e-5 + 1e-6 * ph.cos(),
                -2e-5 + 1e-6 * (1.3 * ph).sin(),
                1e-4 + 5e-7 * ph.sin(),
                4e-7 * k as f64 / 300.0,
            ]
        });
        let mut whole = AmplitudeMeter::default();
        let mut merged = AmplitudeMeter::default();
        for b in &blocks {
            whole.add_block(b);
            let mut one = AmplitudeMeter::default();
            one.add_block(b);
            merged.merge(&one);
        }
        let (a, b) = (whole.take().unwrap(), merged.take().unwrap());
        assert_eq!((a.samples, b.samples), (300, 300));
        assert!((a.lp - b.lp).abs() < 1e-12 * a.lp, "{} {}", a.lp, b.lp);
        assert!((a.hp - b.hp).abs() < 1e-12 * a.hp, "{} {}", a.hp, b.hp);
    }
}
