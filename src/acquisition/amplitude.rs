//! Running vibration amplitude of the discs (MODEL.md §5):
//! A = √(mean((x − x̄)² + (y − ȳ)²)) over the samples seen since the last
//! reading, for the live status line and diagnostics.

use super::block::Block;
use super::channels::Quantity;

/// Sums of one signal, shifted by its first value (which removes the static
/// offset, e.g. the gravity sag, before squaring).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Sums {
    n: u64,
    shift: f64,
    s1: f64,
    s2: f64,
}

impl Sums {
    fn add(&mut self, values: &[f64]) {
        if values.is_empty() {
            return;
        }
        if self.n == 0 {
            self.shift = values[0];
        }
        let (mut s1, mut s2) = (0.0, 0.0);
        for &v in values {
            let d = v - self.shift;
            s1 += d;
            s2 += d * d;
        }
        self.n += values.len() as u64;
        self.s1 += s1;
        self.s2 += s2;
    }

    fn variance(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let n = self.n as f64;
        let mean = self.s1 / n;
        (self.s2 / n - mean * mean).max(0.0)
    }
}

/// Amplitudes of the LP and HP discs from displacement blocks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AmplitudeMeter {
    /// lp x, lp y, hp x, hp y.
    signals: [Sums; 4],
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
        self.add_samples(block.quantity, block.samples_per_channel, &block.data);
    }

    /// Add the samples of a block of `quantity` laid out as
    /// [`Block::data`] (channel-major, `samples_per_channel` each), e.g. a
    /// message's data (other quantities are ignored).
    pub fn add_samples(&mut self, quantity: Quantity, samples_per_channel: usize, data: &[f64]) {
        if quantity != Quantity::Displacement {
            return;
        }
        let names = quantity.channel_names();
        for (sums, name) in
            self.signals
                .iter_mut()
                .zip(["lp_disc_x", "lp_disc_y", "hp_disc_x", "hp_disc_y"])
        {
            let Some(c) = names.iter().position(|n| *n == name) else {
                continue;
            };
            let n = samples_per_channel;
            if let Some(ch) = data.get(c * n..(c + 1) * n) {
                sums.add(ch);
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

    /// Both meters' sums combined (for a second reader with its own period).
    pub fn merge(&mut self, other: &AmplitudeMeter) {
        for (a, b) in self.signals.iter_mut().zip(&other.signals) {
            if b.n == 0 {
                continue;
            }
            if a.n == 0 {
                *a = *b;
                continue;
            }
            // Re-shift b's sums to a's shift: d' = d + (b.shift − a.shift).
            let k = b.shift - a.shift;
            let n = b.n as f64;
            a.s2 += b.s2 + 2.0 * k * b.s1 + n * k * k;
            a.s1 += b.s1 + n * k;
            a.n += b.n;
        }
    }
}
