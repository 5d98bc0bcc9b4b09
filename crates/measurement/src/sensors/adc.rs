//! The memoryless stages at the end of a chain: the probes' static gap
//! ([`offset`]), the accelerometers' converter ([`converter`]: to volts by
//! the sensitivity, clip to ±range, quantize, back) and the probes' linear
//! range ([`range_clip`]). Each counts, per channel, the samples it had to
//! clip.

use super::stage::{in_lanes, Rate, Row, Stage};
use crate::channels::MAX_CHANNELS;
use crate::config::{AdcConfig, ProbeConfig};
use rotor_model::wide::Wide;

/// A bipolar converter: ±range, `bits` of two's complement code.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adc {
    lsb: f64,
    min_code: f64,
    max_code: f64,
}

impl Adc {
    /// From its configuration (bits 2 … 32, range > 0).
    pub fn new(config: &AdcConfig) -> Self {
        let half = 2f64.powi(config.bits as i32 - 1);
        Self {
            lsb: config.range_v / half,
            min_code: -half,
            max_code: half - 1.0,
        }
    }

    /// The quantization step 2·range/2^bits, V.
    pub fn lsb(&self) -> f64 {
        self.lsb
    }

    /// The code nearest to `volts` (rounding half away from zero), clamped
    /// to the code range; and whether it had to be clamped (a NaN reads 0
    /// and counts as clamped).
    #[inline]
    pub fn convert(&self, volts: f64) -> (f64, bool) {
        // Selects, not branches: the converter's loop vectorises.
        let code = (volts / self.lsb).round();
        let hit = !(code >= self.min_code && code <= self.max_code);
        let code = if code > self.max_code {
            self.max_code
        } else {
            code
        };
        let code = if code < self.min_code {
            self.min_code
        } else {
            code
        };
        let code = if code.is_nan() { 0.0 } else { code };
        (code, hit)
    }

    /// The voltage of a code.
    #[inline]
    pub fn volts(&self, code: f64) -> f64 {
        code * self.lsb
    }
}

/// A converter behind a transducer of `sensitivity` V per unit, on every
/// channel of a set: value → volts → code → volts → value.
#[derive(Debug, Clone, PartialEq)]
pub struct Converter {
    adc: Adc,
    sensitivity: f64,
    clipped: Vec<u64>,
    /// AVX2 when the processor has it: the rounding to a code is then an
    /// instruction instead of a call (the same result).
    wide: Wide,
}

impl Converter {
    /// `adc` behind `sensitivity` (V per unit of the value) on `channels`
    /// channels.
    pub fn new(adc: Adc, sensitivity: f64, channels: usize) -> Self {
        Self {
            adc,
            sensitivity,
            clipped: vec![0; channels],
            wide: Wide::detect(),
        }
    }

    /// The converter.
    pub fn adc(&self) -> &Adc {
        &self.adc
    }
}

impl Stage for Converter {
    fn kind(&self) -> &'static str {
        "adc"
    }

    fn rate(&self) -> Rate {
        Rate::Sample
    }

    #[inline]
    fn process(&mut self, values: &mut [f64]) {
        let (adc, sensitivity, counts) = (&self.adc, self.sensitivity, &mut self.clipped);
        self.wide
            .run(move || convert_all(adc, sensitivity, values, counts));
    }

    /// One dispatch to the wide unit for the whole run, on the channels
    /// rounded up to whole four-lane registers (`in_lanes`): a row's
    /// unused values are 0, which converts to 0 without a clip.
    fn process_rows(&mut self, rows: &mut [Row], channels: usize) {
        let (adc, sensitivity, wide) = (&self.adc, self.sensitivity, self.wide);
        let mut hits = [0_u64; MAX_CHANNELS];
        let counts = &mut hits;
        // A dispatch per lane count: closures small enough to be inlined
        // into the function compiled for the wide unit.
        in_lanes!(channels, |L| wide.run(move || convert_rows::<L>(
            adc,
            sensitivity,
            rows,
            counts
        )));
        for (c, h) in self.clipped.iter_mut().zip(hits) {
            *c += h;
        }
    }

    fn clipped(&self) -> Option<&[u64]> {
        Some(&self.clipped)
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
    }
}

/// [`convert_all`] on the first `L` values of every row of `rows`.
#[inline(always)]
fn convert_rows<const L: usize>(
    adc: &Adc,
    sensitivity: f64,
    rows: &mut [Row],
    counts: &mut [u64; MAX_CHANNELS],
) {
    let Some(counts) = counts.first_chunk_mut::<L>() else {
        unreachable!("at most MAX_CHANNELS lanes")
    };
    for row in rows {
        let Some(lanes) = row.first_chunk_mut::<L>() else {
            unreachable!("at most MAX_CHANNELS lanes")
        };
        convert_all(adc, sensitivity, lanes, counts);
    }
}

/// Each of `values` through `adc` behind `sensitivity`, counting clips.
#[inline(always)]
fn convert_all(adc: &Adc, sensitivity: f64, values: &mut [f64], counts: &mut [u64]) {
    for (v, clipped) in values.iter_mut().zip(counts.iter_mut()) {
        let (code, hit) = adc.convert(*v * sensitivity);
        *clipped += u64::from(hit);
        *v = adc.volts(code) / sensitivity;
    }
}

/// The converter of `config` behind `sensitivity` V per unit for
/// `channels` channels. `None` when disabled.
pub fn converter(config: &AdcConfig, sensitivity: f64, channels: usize) -> Option<Converter> {
    config
        .enabled
        .then(|| Converter::new(Adc::new(config), sensitivity, channels))
}

/// A constant added to every channel (the probes' static gap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Offset {
    offset: f64,
    wide: Wide,
}

impl Stage for Offset {
    fn kind(&self) -> &'static str {
        "offset"
    }

    fn rate(&self) -> Rate {
        Rate::Sample
    }

    #[inline]
    fn process(&mut self, values: &mut [f64]) {
        for v in values {
            *v += self.offset;
        }
    }

    /// On whole rows, `offset` on the channels and +0 on the unused
    /// values (0, so they stay 0): a loop of fixed length.
    fn process_rows(&mut self, rows: &mut [Row], channels: usize) {
        let mut add = [0.0; MAX_CHANNELS];
        add[..channels.min(MAX_CHANNELS)].fill(self.offset);
        self.wide.run(move || {
            for row in rows {
                for (v, a) in row.iter_mut().zip(&add) {
                    *v += a;
                }
            }
        });
    }

    fn prime(&mut self, values: &mut [f64]) {
        self.process(values);
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(*self)
    }
}

/// The probes' reading at zero displacement: + `config.gap`.
pub fn offset(config: &ProbeConfig) -> Offset {
    Offset {
        offset: config.gap,
        wide: Wide::detect(),
    }
}

/// Clip every channel to [lo, hi] (a NaN reads lo), counting per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeClip {
    lo: f64,
    hi: f64,
    clipped: Vec<u64>,
}

impl Stage for RangeClip {
    fn kind(&self) -> &'static str {
        "range_clip"
    }

    fn rate(&self) -> Rate {
        Rate::Sample
    }

    #[inline]
    fn process(&mut self, values: &mut [f64]) {
        for (v, clipped) in values.iter_mut().zip(&mut self.clipped) {
            let x = *v;
            if !(x >= self.lo && x <= self.hi) {
                *clipped += 1;
                *v = if x > self.hi { self.hi } else { self.lo };
            }
        }
    }

    fn clipped(&self) -> Option<&[u64]> {
        Some(&self.clipped)
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
    }
}

/// The probes' linear range [min_gap, max_gap] for `channels` channels.
pub fn range_clip(config: &ProbeConfig, channels: usize) -> RangeClip {
    RangeClip {
        lo: config.min_gap,
        hi: config.max_gap,
        clipped: vec![0; channels],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lsb_codes_and_clipping() {
        let adc = Adc::new(&AdcConfig {
            enabled: true,
            bits: 8,
            range_v: 5.0,
        });
        assert_eq!(adc.lsb(), 10.0 / 256.0);
        assert_eq!(adc.convert(7.0), (127.0, true));
        assert_eq!(adc.convert(-7.0), (-128.0, true));
        assert_eq!(adc.convert(0.5 * adc.lsb()), (1.0, false));
        assert_eq!(adc.convert(f64::NAN), (0.0, true));
        let mut stage = Converter::new(adc, 0.5, 2);
        let mut v = [20.0, 0.1];
        stage.process(&mut v);
        assert_eq!(v[0], 127.0 * adc.lsb() / 0.5);
        assert!((v[1] - 0.1).abs() <= 0.5 * adc.lsb() / 0.5);
        assert_eq!(stage.clipped(), Some(&[1, 0][..]));
    }

    #[test]
    fn the_range_clips_and_counts_per_channel() {
        let probe = ProbeConfig::default();
        let mut clip = range_clip(&probe, 3);
        let mut v = [5e-3, 1e-3, f64::NAN];
        clip.process(&mut v);
        assert_eq!(v, [probe.max_gap, 1e-3, probe.min_gap]);
        assert_eq!(clip.clipped(), Some(&[1, 0, 1][..]));
        let mut gap = offset(&probe);
        let mut v = [1e-6];
        gap.prime(&mut v);
        assert_eq!(v[0], probe.gap + 1e-6);
    }

    /// A run of rows gives, bit for bit, what the rows give one by one
    /// (values, clip counts, the unused values left 0), for every channel
    /// count, with values out of range and NaN among them.
    #[test]
    fn runs_of_rows_are_the_rows_one_by_one() {
        use crate::channels::MAX_CHANNELS;
        let probe = ProbeConfig::default();
        let adc = Adc::new(&AdcConfig {
            enabled: true,
            bits: 12,
            range_v: 5.0,
        });
        let value = |k: usize, c: usize| match (k * 5 + c * 3) % 23 {
            0 => f64::NAN,
            1 => -0.0,
            2 => 9e-3,
            m => (m as f64 - 11.0) * 1.7e-4 + probe.gap,
        };
        for n in 1..=MAX_CHANNELS {
            let stages: [Box<dyn Stage>; 3] = [
                Box::new(offset(&probe)),
                Box::new(range_clip(&probe, n)),
                Box::new(Converter::new(adc, 300.0, n)),
            ];
            for stage in stages {
                let (mut by_row, mut by_run) = (stage.clone_box(), stage);
                let mut rows: Vec<Row> = (0..37)
                    .map(|k| std::array::from_fn(|c| if c < n { value(k, c) } else { 0.0 }))
                    .collect();
                let mut want = rows.clone();
                for row in &mut want {
                    by_row.process(&mut row[..n]);
                }
                by_run.process_rows(&mut rows[..30], n);
                by_run.process_rows(&mut rows[30..], n);
                for (a, b) in want.iter().zip(&rows) {
                    assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{n}");
                }
                assert_eq!(by_row.clipped(), by_run.clipped(), "{n}");
            }
        }
    }
}
