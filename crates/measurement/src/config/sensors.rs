//! The `sensors:` section of a rig configuration. Every struct denies
//! unknown keys and has documented defaults (those of a typical industrial
//! acquisition: 100 mV/g IEPE accelerometers into a 24-bit ±5 V
//! delta-sigma input sampled at 25.6 kHz, eddy-current probes), so a file
//! without the section still loads.

use serde::{Deserialize, Serialize};

/// Standard gravity, m/s² (1 g, for datasheet units).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// How the channels turn physical values into samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// The full chains of [`AccelerometerConfig`] and [`ProbeConfig`].
    #[default]
    Realistic,
    /// Every D-th physical value, untouched: acceleration in m/s²,
    /// displacement in m (no gap, noise, filter or ADC).
    Ideal,
}

/// Additive white Gaussian noise, given as a one-sided amplitude spectral
/// density in the channel's unit per √Hz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// Whether the noise is added at all.
    pub enabled: bool,
    /// One-sided density ρ, unit/√Hz (≥ 0). Added at the output rate fs
    /// after the anti-alias filter, with standard deviation
    /// σ = ρ·√(fs/2) per sample, so the output's one-sided PSD is ρ² over
    /// the whole output band 0 … fs/2, the pass band included
    /// ([`crate::sensors::noise`]).
    pub density: f64,
}

/// The digital anti-alias low-pass every realistic channel runs at the step
/// rate before it keeps every D-th value.
///
/// With the defaults at 51.2 kHz steps and 25.6 kHz samples (corner
/// 11.52 kHz, order 12; exact gains from the closed form of
/// [`crate::sensors::filter::butterworth_gain`]): −0.002 dB at 9 kHz,
/// −0.04 dB at 10 kHz, −3 dB at 11.52 kHz, −16.5 dB at the output Nyquist
/// frequency 12.8 kHz, −33 dB at 14.08 kHz (0.55·fs, the lowest frequency
/// whose alias lands inside the pass band), −45 dB at 15 kHz, −58 dB at
/// 16 kHz and −124 dB at 20 kHz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntiAliasConfig {
    /// Whether to filter (off: plain decimation, which aliases).
    pub enabled: bool,
    /// Butterworth order, 1 … 24. Default 12.
    pub order: u32,
    /// −3 dB corner as a fraction of the output rate
    /// `acquisition.sample_rate_hz`, in (0, 0.5). Default 0.45, the pass
    /// band edge of a delta-sigma ADC: 11.52 kHz at 25.6 kHz.
    pub corner_fraction: f64,
}

impl Default for AntiAliasConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            order: 12,
            corner_fraction: 0.45,
        }
    }
}

/// First-order AC coupling of the IEPE signal conditioner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HighPassConfig {
    /// Whether the coupling is there (off: DC coupled).
    pub enabled: bool,
    /// −3 dB corner, Hz, below half the output rate. Default 0.5 Hz.
    pub corner_hz: f64,
}

/// The analog-to-digital converter of an accelerometer input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdcConfig {
    /// Whether to clip and quantize (off: the filtered voltage as is).
    pub enabled: bool,
    /// Resolution, 2 … 32 bits. Default 24.
    pub bits: u32,
    /// Input range ±range_v, V (> 0). Default 5 V. The step is
    /// LSB = 2·range_v/2^bits; codes run from −2^(bits−1) to 2^(bits−1) − 1.
    pub range_v: f64,
}

/// The housing between the support point and the accelerometer: a lightly
/// damped single degree of freedom through which the defect's impacts ring
/// (the structural resonance that envelope analysis demodulates).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResonanceConfig {
    /// Whether the path resonates (off: the accelerometer reads the support
    /// point's acceleration).
    pub enabled: bool,
    /// Natural frequency fn, Hz, below half the output rate. Default 5 kHz.
    pub frequency_hz: f64,
    /// Damping ratio ζ in (0, 1]. Default 0.03 (Q ≈ 17).
    pub damping_ratio: f64,
}

impl ResonanceConfig {
    /// The band to demodulate for envelope analysis: fn ± 20 %.
    pub fn envelope_band_hz(&self) -> (f64, f64) {
        (0.8 * self.frequency_hz, 1.2 * self.frequency_hz)
    }
}

/// One accelerometer chain per housing axis: housing resonance →
/// anti-alias → decimation → noise → IEPE high-pass → ADC (to volts by
/// the sensitivity, clip, quantize, back to m/s²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AccelerometerConfig {
    /// Sensitivity, V/(m/s²) (> 0). Default 0.1/9.80665 = 100 mV/g.
    pub sensitivity: f64,
    /// Sensor and input noise, (m/s²)/√Hz. Default on, 5 µg/√Hz
    /// = 4.903325e-5 (m/s²)/√Hz.
    pub noise: NoiseConfig,
    /// IEPE coupling. Default on, 0.5 Hz.
    pub high_pass: HighPassConfig,
    /// Converter. Default on, 24 bits, ±5 V.
    pub adc: AdcConfig,
    /// Housing resonance. Default on, 5 kHz, ζ = 0.03.
    pub housing_resonance: ResonanceConfig,
}

impl Default for AccelerometerConfig {
    fn default() -> Self {
        Self {
            sensitivity: 0.1 / STANDARD_GRAVITY,
            noise: NoiseConfig {
                enabled: true,
                density: 5.0e-6 * STANDARD_GRAVITY,
            },
            high_pass: HighPassConfig {
                enabled: true,
                corner_hz: 0.5,
            },
            adc: AdcConfig {
                enabled: true,
                bits: 24,
                range_v: 5.0,
            },
            housing_resonance: ResonanceConfig {
                enabled: true,
                frequency_hz: 5_000.0,
                damping_ratio: 0.03,
            },
        }
    }
}

/// One eddy-current probe per support axis, mounted on the negative side of
/// its axis and looking along it, so its gap is `gap + displacement`: the
/// reading rises with the displacement. Chain: displacement → anti-alias →
/// decimation → + gap → noise → clip to [min_gap, max_gap]. Output in m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProbeConfig {
    /// Static gap, m: the reading at zero displacement. Default 1.25e-3 m
    /// (the middle of the linear range).
    pub gap: f64,
    /// Smallest gap of the linear range, m; readings clip to it. Default
    /// 0.25e-3 m.
    pub min_gap: f64,
    /// Largest gap of the linear range, m; readings clip to it. Default
    /// 2.25e-3 m.
    pub max_gap: f64,
    /// Probe and driver noise, m/√Hz. Default on, 1e-9 m/√Hz (0.11 µm rms
    /// over a 12.8 kHz band).
    pub noise: NoiseConfig,
}

impl Default for ProbeConfig {
    fn default() -> Self {
        Self {
            gap: 1.25e-3,
            min_gap: 0.25e-3,
            max_gap: 2.25e-3,
            noise: NoiseConfig {
                enabled: true,
                density: 1.0e-9,
            },
        }
    }
}

/// The keyphasors (`crate::sensors::keyphasor`): one once-per-revolution
/// pulse per rotor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct KeyphasorConfig {
    /// RMS timing jitter of each pulse, s, 0 … 1e-4 (100 µs). Default 0,
    /// filled by `realism:` where left at 0 (`paper` 0, `lab` 1 µs,
    /// `engine` 3 µs).
    pub timing_jitter_s: f64,
}

/// Accelerometers on every support housing and displacement probes at the
/// discs and every support, x and y each, and a keyphasor per rotor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsConfig {
    /// Realistic chains (default) or ideal sampling.
    pub kind: SensorKind,
    /// Seed of every noise stream (each channel uses the stream of its
    /// place, [`crate::channels`]). Default 0.
    pub seed: u64,
    /// Anti-alias filter shared by all realistic channels.
    pub anti_alias: AntiAliasConfig,
    /// Housing accelerometers.
    pub accelerometers: AccelerometerConfig,
    /// Displacement probes.
    pub probes: ProbeConfig,
    /// Keyphasors.
    pub keyphasor: KeyphasorConfig,
    /// What the signal environment adds to the housing accelerometers
    /// (set by `realism:` unless given; none for `realism: paper`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<super::EnvironmentConfig>,
}

impl Default for SensorsConfig {
    fn default() -> Self {
        Self {
            kind: SensorKind::Realistic,
            seed: 0,
            anti_alias: AntiAliasConfig::default(),
            accelerometers: AccelerometerConfig::default(),
            probes: ProbeConfig::default(),
            keyphasor: KeyphasorConfig::default(),
            environment: None,
        }
    }
}

/// A sensor setting that breaks a rule: the field (relative to `sensors.`),
/// its value and the rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field `sensors.{field}` = {value}: {rule}")]
pub struct SensorConfigError {
    /// Dotted path below `sensors`.
    pub field: String,
    /// The offending value, as text.
    pub value: String,
    /// The rule it breaks.
    pub rule: String,
}

fn err(field: &str, value: impl ToString, rule: &str) -> SensorConfigError {
    SensorConfigError {
        field: field.to_string(),
        value: value.to_string(),
        rule: rule.to_string(),
    }
}

fn positive(field: &str, v: f64) -> Result<(), SensorConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(err(field, v, "must be finite and > 0"))
    }
}

fn below_nyquist(field: &str, v: f64, sample_rate_hz: f64) -> Result<(), SensorConfigError> {
    positive(field, v)?;
    if v < 0.5 * sample_rate_hz {
        Ok(())
    } else {
        Err(err(
            field,
            v,
            &format!(
                "must lie below half the output rate ({} Hz)",
                0.5 * sample_rate_hz
            ),
        ))
    }
}

impl NoiseConfig {
    fn check(&self, field: &str) -> Result<(), SensorConfigError> {
        if self.density.is_finite() && self.density >= 0.0 {
            Ok(())
        } else {
            Err(err(
                &format!("{field}.density"),
                self.density,
                "must be finite and >= 0",
            ))
        }
    }
}

impl SensorsConfig {
    /// Check every rule; `sample_rate_hz` is the output rate
    /// (`acquisition.sample_rate_hz`).
    pub fn check(&self, sample_rate_hz: f64) -> Result<(), SensorConfigError> {
        let aa = &self.anti_alias;
        if !(1..=24).contains(&aa.order) {
            return Err(err("anti_alias.order", aa.order, "must be 1 … 24"));
        }
        if !(aa.corner_fraction > 0.0 && aa.corner_fraction < 0.5) {
            return Err(err(
                "anti_alias.corner_fraction",
                aa.corner_fraction,
                "must lie strictly between 0 and 0.5 (of the output rate)",
            ));
        }
        let a = &self.accelerometers;
        positive("accelerometers.sensitivity", a.sensitivity)?;
        a.noise.check("accelerometers.noise")?;
        below_nyquist(
            "accelerometers.high_pass.corner_hz",
            a.high_pass.corner_hz,
            sample_rate_hz,
        )?;
        if !(2..=32).contains(&a.adc.bits) {
            return Err(err("accelerometers.adc.bits", a.adc.bits, "must be 2 … 32"));
        }
        positive("accelerometers.adc.range_v", a.adc.range_v)?;
        let r = &a.housing_resonance;
        below_nyquist(
            "accelerometers.housing_resonance.frequency_hz",
            r.frequency_hz,
            sample_rate_hz,
        )?;
        if !(r.damping_ratio > 0.0 && r.damping_ratio <= 1.0) {
            return Err(err(
                "accelerometers.housing_resonance.damping_ratio",
                r.damping_ratio,
                "must lie in (0, 1]",
            ));
        }
        let p = &self.probes;
        for (name, v) in [
            ("probes.gap", p.gap),
            ("probes.min_gap", p.min_gap),
            ("probes.max_gap", p.max_gap),
        ] {
            if !v.is_finite() {
                return Err(err(name, v, "must be finite"));
            }
        }
        if p.max_gap <= p.min_gap {
            return Err(err(
                "probes.max_gap",
                p.max_gap,
                "must be larger than probes.min_gap",
            ));
        }
        if !(p.min_gap..=p.max_gap).contains(&p.gap) {
            return Err(err(
                "probes.gap",
                p.gap,
                "must lie within [probes.min_gap, probes.max_gap]",
            ));
        }
        p.noise.check("probes.noise")?;
        let jitter = self.keyphasor.timing_jitter_s;
        let most = crate::sensors::keyphasor::MAX_TIMING_JITTER_S;
        if !(jitter.is_finite() && (0.0..=most).contains(&jitter)) {
            return Err(err(
                "keyphasor.timing_jitter_s",
                jitter,
                &format!("must lie in [0, {most}] s"),
            ));
        }
        if let Some(e) = &self.environment {
            e.check(sample_rate_hz)
                .map_err(|e| err(&format!("environment.{}", e.field), e.value, &e.rule))?;
        }
        Ok(())
    }
}
