//! The memoryless stages at the end of a chain: the probes' static gap
//! ([`offset`]), the accelerometers' converter ([`converter`]: to volts by
//! the sensitivity, clip to ±range, quantize, back) and the probes' linear
//! range ([`range_clip`]). Each counts, per channel, the samples it had to
//! clip.

use super::stage::{Rate, Row, Stage};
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

    /// One dispatch to the wide unit for the whole run.
    fn process_rows(&mut self, rows: &mut [Row], channels: usize) {
        let (adc, sensitivity, counts) = (&self.adc, self.sensitivity, &mut self.clipped);
        self.wide.run(move || {
            for row in rows {
                convert_all(adc, sensitivity, &mut row[..channels], counts);
            }
        });
    }

    fn clipped(&self) -> Option<&[u64]> {
        Some(&self.clipped)
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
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

    fn prime(&mut self, values: &mut [f64]) {
        self.process(values);
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(*self)
    }
}

/// The probes' reading at zero displacement: + `config.gap`.
pub fn offset(config: &ProbeConfig) -> Offset {
    Offset { offset: config.gap }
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
}
