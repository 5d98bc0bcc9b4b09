//! Running vibration amplitude of the discs (MODEL.md §5):
//! A = √(mean((x − x̄)² + (y − ȳ)²)) over the samples seen since the last
//! reading, for the live status line and diagnostics.

use super::block::Block;
use super::channels::Quantity;

/// Welford's running mean and variance of one signal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Running {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Running {
    #[inline]
    fn push(&mut self, v: f64) {
        self.n += 1;
        let d = v - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (v - self.mean);
    }

    fn variance(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.m2 / self.n as f64
        }
    }
}

/// Amplitudes of the LP and HP discs from displacement blocks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AmplitudeMeter {
    /// lp x, lp y, hp x, hp y.
    signals: [Running; 4],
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
        if block.quantity != Quantity::Displacement {
            return;
        }
        for (running, name) in
            self.signals
                .iter_mut()
                .zip(["lp_disc_x", "lp_disc_y", "hp_disc_x", "hp_disc_y"])
        {
            if let Some(ch) = block.channel_by_name(name) {
                for &v in ch {
                    running.push(v);
                }
            }
        }
    }

    /// The amplitudes since the last reading (`None` before any sample),
    /// and start afresh.
    pub fn take(&mut self) -> Option<Amplitudes> {
        let s = std::mem::take(&mut self.signals);
        (s[0].n > 0).then(|| Amplitudes {
            lp: (s[0].variance() + s[1].variance()).sqrt(),
            hp: (s[2].variance() + s[3].variance()).sqrt(),
            samples: s[0].n,
        })
    }
}
