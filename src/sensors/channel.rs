//! Single channels. Each is fed the physical value at every integration
//! step and emits one sample every D steps (D = step rate / output rate):
//! on the D-th push, the 2D-th, and so on ([`Channel::push`]), or at the
//! instants its caller names ([`Channel::feed`]).
//!
//! Realistic channels run their filters and noise at the step rate and
//! pick every D-th filtered value; the anti-alias low-pass in front of the
//! pick is what keeps content above the output Nyquist frequency from
//! folding into the band. Every filter starts in the steady state of the
//! first value pushed, so a record has no start-up transient.

use super::config::{AccelerometerConfig, AdcConfig, AntiAliasConfig, ProbeConfig};
use super::filter::{butterworth_lowpass, first_order_highpass, housing_resonance};
use super::filter::{Biquad, Cascade};
use super::noise::GaussianNoise;

/// The sampling grid of a channel: step rate and decimation factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Integration step rate 1/dt, Hz.
    pub step_rate_hz: f64,
    /// Steps per output sample D (≥ 1).
    pub decimation: u32,
}

impl Timing {
    /// From the integration step and the output rate (the step rate must be
    /// a whole multiple of it, as `RigConfig` validation ensures).
    pub fn new(time_step: f64, sample_rate_hz: f64) -> Self {
        let step_rate_hz = 1.0 / time_step;
        let decimation = (step_rate_hz / sample_rate_hz).round().max(1.0) as u32;
        Self {
            step_rate_hz,
            decimation,
        }
    }

    /// Output rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.step_rate_hz / f64::from(self.decimation)
    }
}

/// What every channel does. A channel runs at the step rate and is either
/// clocked by its own counter ([`Channel::push`]: a sample on the D-th
/// push, the 2D-th, …) or by the caller ([`Channel::feed`]: a sample
/// whenever the caller says the step is a sampling instant), never both.
pub trait Channel {
    /// Feed the physical value of one integration step; `sampling`: this
    /// step is a sampling instant, and the output sample is returned.
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64>;

    /// Feed the physical value of one integration step; on every D-th call
    /// the output sample.
    fn push(&mut self, physical: f64) -> Option<f64>;

    /// Forget the filters' state and the sample count (after a simulation
    /// reset): the next value primes the filters again. Noise streams go
    /// on where they were.
    fn reset(&mut self);
}

/// Counts pushes and says when to emit.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Decimator {
    factor: u32,
    count: u32,
}

impl Decimator {
    fn new(factor: u32) -> Self {
        Self {
            factor: factor.max(1),
            count: 0,
        }
    }

    #[inline]
    fn tick(&mut self) -> bool {
        self.count += 1;
        if self.count == self.factor {
            self.count = 0;
            true
        } else {
            false
        }
    }
}

/// Every D-th physical value, untouched.
#[derive(Debug, Clone, PartialEq)]
pub struct IdealChannel {
    decimator: Decimator,
}

impl IdealChannel {
    /// On the grid `timing`.
    pub fn new(timing: Timing) -> Self {
        Self {
            decimator: Decimator::new(timing.decimation),
        }
    }
}

impl Channel for IdealChannel {
    #[inline]
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64> {
        sampling.then_some(physical)
    }

    #[inline]
    fn push(&mut self, physical: f64) -> Option<f64> {
        let sampling = self.decimator.tick();
        self.feed(physical, sampling)
    }

    fn reset(&mut self) {
        self.decimator.count = 0;
    }
}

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
    /// to the code range; and whether it had to be clamped.
    #[inline]
    pub fn convert(&self, volts: f64) -> (f64, bool) {
        let code = (volts / self.lsb).round();
        if code > self.max_code {
            (self.max_code, true)
        } else if code < self.min_code {
            (self.min_code, true)
        } else if code.is_nan() {
            (0.0, true)
        } else {
            (code, false)
        }
    }

    /// The voltage of a code.
    #[inline]
    pub fn volts(&self, code: f64) -> f64 {
        code * self.lsb
    }
}

/// A housing accelerometer and its input: housing resonance → sensitivity
/// (m/s² to V) → white noise → IEPE high-pass → anti-alias low-pass →
/// every D-th value → ADC (clip to ±range, quantize) → back to m/s² by the
/// sensitivity. The output unit is m/s²; a clipped sample reads the end of
/// the range.
#[derive(Debug, Clone)]
pub struct AccelerometerChannel {
    resonance: Option<Biquad>,
    sensitivity: f64,
    noise: Option<GaussianNoise>,
    high_pass: Option<Biquad>,
    anti_alias: Option<Cascade>,
    adc: Option<Adc>,
    decimator: Decimator,
    primed: bool,
    clipped: u64,
}

/// The anti-alias filter of a configuration on a grid, if enabled.
fn anti_alias(config: &AntiAliasConfig, timing: Timing) -> Option<Cascade> {
    config.enabled.then(|| {
        butterworth_lowpass(
            config.order,
            config.corner_fraction * timing.sample_rate_hz(),
            timing.step_rate_hz,
        )
    })
}

/// Per-step standard deviation of white noise whose one-sided density is
/// `density` at step rate `step_rate_hz`: σ = ρ·√(fs/2).
pub fn noise_sigma(density: f64, step_rate_hz: f64) -> f64 {
    density * (0.5 * step_rate_hz).sqrt()
}

impl AccelerometerChannel {
    /// The chain of `config` with anti-alias filter `aa` on grid `timing`;
    /// its noise is stream `stream` of `seed`.
    pub fn new(
        config: &AccelerometerConfig,
        aa: &AntiAliasConfig,
        timing: Timing,
        seed: u64,
        stream: u64,
    ) -> Self {
        let fs = timing.step_rate_hz;
        let r = &config.housing_resonance;
        let n = &config.noise;
        Self {
            resonance: r
                .enabled
                .then(|| housing_resonance(r.frequency_hz, r.damping_ratio, fs)),
            sensitivity: config.sensitivity,
            noise: (n.enabled && n.density > 0.0).then(|| {
                GaussianNoise::new(
                    seed,
                    stream,
                    noise_sigma(n.density * config.sensitivity, fs),
                )
            }),
            high_pass: config
                .high_pass
                .enabled
                .then(|| first_order_highpass(config.high_pass.corner_hz, fs)),
            anti_alias: anti_alias(aa, timing),
            adc: config.adc.enabled.then(|| Adc::new(&config.adc)),
            decimator: Decimator::new(timing.decimation),
            primed: false,
            clipped: 0,
        }
    }

    /// Output samples that hit the end of the ADC range so far.
    pub fn clipped(&self) -> u64 {
        self.clipped
    }

    /// The converter, if enabled.
    pub fn adc(&self) -> Option<&Adc> {
        self.adc.as_ref()
    }

    /// The anti-alias filter, if enabled.
    pub fn anti_alias(&self) -> Option<&Cascade> {
        self.anti_alias.as_ref()
    }

    fn prime(&mut self, accel: f64) {
        let housing = match &mut self.resonance {
            Some(r) => r.prime(accel),
            None => accel,
        };
        let mut v = housing * self.sensitivity;
        if let Some(hp) = &mut self.high_pass {
            v = hp.prime(v);
        }
        if let Some(aa) = &mut self.anti_alias {
            aa.prime(v);
        }
        self.primed = true;
    }
}

impl Channel for AccelerometerChannel {
    /// `physical`: the support point's acceleration, m/s², from the
    /// equations of motion (without the static 1 g, which the IEPE coupling
    /// would remove anyway).
    #[inline]
    fn push(&mut self, physical: f64) -> Option<f64> {
        let sampling = self.decimator.tick();
        self.feed(physical, sampling)
    }

    fn reset(&mut self) {
        if let Some(r) = &mut self.resonance {
            r.reset();
        }
        if let Some(hp) = &mut self.high_pass {
            hp.reset();
        }
        if let Some(aa) = &mut self.anti_alias {
            aa.reset();
        }
        self.decimator.count = 0;
        self.primed = false;
    }

    /// `physical`: the support point's acceleration, m/s².
    #[inline]
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64> {
        if !self.primed {
            self.prime(physical);
        }
        let housing = match &mut self.resonance {
            Some(r) => r.process(physical),
            None => physical,
        };
        let mut v = housing * self.sensitivity;
        if let Some(noise) = &mut self.noise {
            v += noise.sample();
        }
        if let Some(hp) = &mut self.high_pass {
            v = hp.process(v);
        }
        if let Some(aa) = &mut self.anti_alias {
            v = aa.process(v);
        }
        if !sampling {
            return None;
        }
        if let Some(adc) = &self.adc {
            let (code, clipped) = adc.convert(v);
            self.clipped += u64::from(clipped);
            v = adc.volts(code);
        }
        Some(v / self.sensitivity)
    }
}

/// An eddy-current displacement probe: gap + displacement → white noise →
/// anti-alias low-pass → every D-th value → clip to the linear range.
/// Output in m (the gap).
#[derive(Debug, Clone)]
pub struct ProbeChannel {
    gap: f64,
    range: (f64, f64),
    noise: Option<GaussianNoise>,
    anti_alias: Option<Cascade>,
    decimator: Decimator,
    primed: bool,
    clipped: u64,
}

impl ProbeChannel {
    /// The chain of `config` with anti-alias filter `aa` on grid `timing`;
    /// its noise is stream `stream` of `seed`.
    pub fn new(
        config: &ProbeConfig,
        aa: &AntiAliasConfig,
        timing: Timing,
        seed: u64,
        stream: u64,
    ) -> Self {
        let n = &config.noise;
        Self {
            gap: config.gap,
            range: (config.min_gap, config.max_gap),
            noise: (n.enabled && n.density > 0.0).then(|| {
                GaussianNoise::new(seed, stream, noise_sigma(n.density, timing.step_rate_hz))
            }),
            anti_alias: anti_alias(aa, timing),
            decimator: Decimator::new(timing.decimation),
            primed: false,
            clipped: 0,
        }
    }

    /// Output samples that hit an end of the linear range so far.
    pub fn clipped(&self) -> u64 {
        self.clipped
    }
}

impl Channel for ProbeChannel {
    /// `physical`: the displacement along the probe's axis, m.
    #[inline]
    fn push(&mut self, physical: f64) -> Option<f64> {
        let sampling = self.decimator.tick();
        self.feed(physical, sampling)
    }

    fn reset(&mut self) {
        if let Some(aa) = &mut self.anti_alias {
            aa.reset();
        }
        self.decimator.count = 0;
        self.primed = false;
    }

    /// `physical`: the displacement along the probe's axis, m.
    #[inline]
    fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64> {
        let mut v = self.gap + physical;
        if !self.primed {
            if let Some(aa) = &mut self.anti_alias {
                aa.prime(v);
            }
            self.primed = true;
        }
        if let Some(noise) = &mut self.noise {
            v += noise.sample();
        }
        if let Some(aa) = &mut self.anti_alias {
            v = aa.process(v);
        }
        if !sampling {
            return None;
        }
        let (lo, hi) = self.range;
        if v < lo || v > hi || v.is_nan() {
            self.clipped += 1;
            v = if v > hi { hi } else { lo };
        }
        Some(v)
    }
}
