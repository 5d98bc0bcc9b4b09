//! `realism: paper | lab | engine` and the signal environment it selects
//! (README "Realism levels"): what lies between the bearing and a housing
//! accelerometer besides the rig's own dynamics — a transfer path, tonal
//! sources at orders of the rotor speeds, electrical hum and broadband flow
//! noise — and the cage slip and drive-speed fluctuation of the level.

use serde::{Deserialize, Serialize};

/// How much of a real machine's signal environment the rig adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Realism {
    /// The papers' physics and the sensor chain as they are (the default):
    /// nothing added, output unchanged to the byte.
    #[default]
    Paper,
    /// A laboratory rig: a short transfer path with one mode, mild hum, a
    /// gear-mesh tone, some flow and bearing noise, 0.5 % random slip.
    Lab,
    /// An engine casing: a long, lossy transfer path with four casing modes
    /// that differ per housing and axis, strong blade-passing and gear-mesh
    /// tones with sidebands and random modulation, hum, flow and bearing
    /// noise through the casing modes, 1 % random slip.
    Engine,
}

/// The rotor a tonal source turns with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RotorName {
    /// The low-pressure rotor (fL).
    Lp,
    /// The high-pressure rotor (fH).
    Hp,
}

/// A tone at an order of a rotor's speed (blade passing, gear mesh), as a
/// real source makes it: amplitude·(1 + a(t))·(1 + m·cos(φ + β))·
/// sin(order·φ + p(t) + phase of the channel), m/s². The shaft-rate
/// modulation m puts sidebands at order ± 1; a(t) and p(t) are random
/// (Ornstein–Uhlenbeck, RMS `jitter`, correlated over
/// `correlation_revolutions` turns of the rotor), so the tone is not a
/// constant sinusoid that synchronous averaging removes exactly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToneConfig {
    /// The rotor.
    pub rotor: RotorName,
    /// The order (e.g. the blade count).
    pub order: f64,
    /// Amplitude at the source, m/s².
    pub amplitude: f64,
    /// Depth m of the shaft-rate amplitude modulation, 0 … 1.
    #[serde(default)]
    pub sidebands: f64,
    /// RMS of the random amplitude modulation (relative) and of the random
    /// phase modulation (rad), 0 … 1.
    #[serde(default)]
    pub jitter: f64,
    /// Correlation time of the random modulation, in turns of the rotor.
    #[serde(default = "default_correlation_revolutions")]
    pub correlation_revolutions: f64,
}

fn default_correlation_revolutions() -> f64 {
    3.0
}

/// Mains hum picked up by the cables: the fundamental and its harmonics,
/// the k-th at amplitude/k, each with a phase of its own on each channel
/// (the cables run different ways).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumConfig {
    /// Mains frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude of the fundamental, m/s² equivalent.
    pub amplitude: f64,
    /// Harmonics including the fundamental.
    pub harmonics: u32,
}

/// One structural mode of the casing on the way from a source to a housing
/// accelerometer: a resonant band-pass of peak gain `gain` at
/// `frequency_hz`, H(s') = gain·2ζ·s'/(1 + 2ζ·s' + s'²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeConfig {
    /// Natural frequency, Hz (below half the output rate).
    pub frequency_hz: f64,
    /// Damping ratio ζ, (0, 1].
    pub damping_ratio: f64,
    /// Gain at the natural frequency.
    pub gain: f64,
}

/// The path to each housing accelerometer: the bearing's signal at `gain`
/// joins the casing's own sources (tones, flow noise), and all of it
/// passes the casing's modes, y = u + Σ Hm(u) (modal superposition). Every
/// housing and axis has its own path: each mode's natural frequency,
/// damping and gain are scattered by a seeded factor 1 + `scatter`·U,
/// U uniform in [−1, 1], per channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathConfig {
    /// Gain of the bearing's signal on the way (≤ 1: it attenuates).
    pub gain: f64,
    /// The casing's modes, nominal (at most [`MAX_MODES`]).
    pub modes: Vec<ModeConfig>,
    /// Relative scatter of the modes between channels, [0, 0.5).
    #[serde(default)]
    pub scatter: f64,
    /// Seed of the scatter, of the tones' and the hum's phases per channel
    /// and of the random modulations.
    #[serde(default)]
    pub seed: u64,
}

/// The most casing modes a path may have.
pub const MAX_MODES: usize = 8;

/// The most tonal sources.
pub const MAX_TONES: usize = 16;

/// The most hum harmonics.
pub const MAX_HUM_HARMONICS: u32 = 20;

/// Broadband noise of the flow over the casing, coloured: white of
/// one-sided density `density` below `corner_hz`, falling as 1/f above it
/// (a first-order low-pass), before the casing's modes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowNoiseConfig {
    /// One-sided density below the corner, (m/s²)/√Hz.
    pub density: f64,
    /// Corner of the low-pass, Hz.
    pub corner_hz: f64,
}

/// Everything a realism level adds to the housing accelerometers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentConfig {
    /// Sources to housing.
    pub path: PathConfig,
    /// Tonal sources.
    pub tones: Vec<ToneConfig>,
    /// Electrical hum.
    pub hum: HumConfig,
    /// Broadband flow noise.
    pub flow_noise: FlowNoiseConfig,
    /// A healthy bearing's own broadband noise (roughness of the contacts),
    /// one-sided density at the bearing, (m/s²)/√Hz, at a contact load of
    /// 1 kN and growing in proportion to it.
    pub bearing_noise_density: f64,
}

/// A setting of the environment that breaks a rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field `sensors.environment.{field}` = {value}: {rule}")]
pub struct EnvironmentError {
    /// Dotted path below `sensors.environment`.
    pub field: String,
    /// The offending value, as text.
    pub value: String,
    /// The rule it breaks.
    pub rule: String,
}

impl EnvironmentConfig {
    /// Check every rule; `sample_rate_hz` is the output rate.
    pub fn check(&self, sample_rate_hz: f64) -> Result<(), EnvironmentError> {
        let fail = |field: String, value: &dyn ToString, rule: &str| {
            Err(EnvironmentError {
                field,
                value: value.to_string(),
                rule: rule.to_string(),
            })
        };
        let finite_in = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v < hi;
        let p = &self.path;
        if !finite_in(p.gain, 0.0, f64::MAX) {
            return fail("path.gain".into(), &p.gain, "must be finite and >= 0");
        }
        if p.modes.len() > MAX_MODES {
            return fail("path.modes".into(), &p.modes.len(), "at most 8 modes");
        }
        if !finite_in(p.scatter, 0.0, 0.5) {
            return fail("path.scatter".into(), &p.scatter, "must lie in [0, 0.5)");
        }
        // The highest a scattered mode can go stays below the output band's end.
        let top = 0.5 * sample_rate_hz / (1.0 + p.scatter);
        for (i, m) in p.modes.iter().enumerate() {
            if !(m.frequency_hz > 0.0 && m.frequency_hz < top) {
                return fail(
                    format!("path.modes[{i}].frequency_hz"),
                    &m.frequency_hz,
                    "must lie in (0, output rate/2/(1 + scatter))",
                );
            }
            if !(m.damping_ratio > 0.0 && m.damping_ratio * (1.0 + p.scatter) <= 1.0) {
                return fail(
                    format!("path.modes[{i}].damping_ratio"),
                    &m.damping_ratio,
                    "must lie in (0, 1/(1 + scatter)]",
                );
            }
            if !finite_in(m.gain, 0.0, 1e3) {
                return fail(
                    format!("path.modes[{i}].gain"),
                    &m.gain,
                    "must lie in [0, 1000)",
                );
            }
        }
        if self.tones.len() > MAX_TONES {
            return fail("tones".into(), &self.tones.len(), "at most 16 tones");
        }
        for (i, t) in self.tones.iter().enumerate() {
            if !finite_in(t.order, 0.0, 1e4) {
                return fail(
                    format!("tones[{i}].order"),
                    &t.order,
                    "must lie in [0, 10000)",
                );
            }
            if !finite_in(t.amplitude, 0.0, f64::MAX) {
                return fail(
                    format!("tones[{i}].amplitude"),
                    &t.amplitude,
                    "must be finite and >= 0",
                );
            }
            if !finite_in(t.sidebands, 0.0, 1.0 + f64::EPSILON) {
                return fail(
                    format!("tones[{i}].sidebands"),
                    &t.sidebands,
                    "must lie in [0, 1]",
                );
            }
            if !finite_in(t.jitter, 0.0, 1.0 + f64::EPSILON) {
                return fail(
                    format!("tones[{i}].jitter"),
                    &t.jitter,
                    "must lie in [0, 1]",
                );
            }
            if !finite_in(t.correlation_revolutions, 0.1, 1e4) {
                return fail(
                    format!("tones[{i}].correlation_revolutions"),
                    &t.correlation_revolutions,
                    "must lie in [0.1, 10000)",
                );
            }
        }
        let h = &self.hum;
        if !(h.frequency_hz > 0.0
            && h.frequency_hz * f64::from(h.harmonics.max(1)) < 0.5 * sample_rate_hz)
        {
            return fail(
                "hum.frequency_hz".into(),
                &h.frequency_hz,
                "must be > 0, its harmonics below output rate/2",
            );
        }
        if h.harmonics > MAX_HUM_HARMONICS {
            return fail("hum.harmonics".into(), &h.harmonics, "at most 20");
        }
        if !finite_in(h.amplitude, 0.0, f64::MAX) {
            return fail(
                "hum.amplitude".into(),
                &h.amplitude,
                "must be finite and >= 0",
            );
        }
        let f = &self.flow_noise;
        if !finite_in(f.density, 0.0, f64::MAX) {
            return fail(
                "flow_noise.density".into(),
                &f.density,
                "must be finite and >= 0",
            );
        }
        if !(f.corner_hz > 0.0 && f.corner_hz < 0.5 * sample_rate_hz) {
            return fail(
                "flow_noise.corner_hz".into(),
                &f.corner_hz,
                "must lie in (0, output rate/2)",
            );
        }
        if !finite_in(self.bearing_noise_density, 0.0, f64::MAX) {
            return fail(
                "bearing_noise_density".into(),
                &self.bearing_noise_density,
                "must be finite and >= 0",
            );
        }
        Ok(())
    }
}

impl Realism {
    /// The documented defaults of the level (`None` for `paper`).
    pub fn environment(self) -> Option<EnvironmentConfig> {
        let mode = |frequency_hz, damping_ratio, gain| ModeConfig {
            frequency_hz,
            damping_ratio,
            gain,
        };
        let tone = |rotor, order, amplitude, sidebands, jitter| ToneConfig {
            rotor,
            order,
            amplitude,
            sidebands,
            jitter,
            correlation_revolutions: default_correlation_revolutions(),
        };
        match self {
            Realism::Paper => None,
            Realism::Lab => Some(EnvironmentConfig {
                path: PathConfig {
                    gain: 0.7,
                    modes: vec![mode(3_200.0, 0.05, 2.0)],
                    scatter: 0.1,
                    seed: 0,
                },
                // A 41-tooth gear on the LP drive shaft.
                tones: vec![tone(RotorName::Lp, 41.0, 0.2, 0.2, 0.05)],
                hum: HumConfig {
                    frequency_hz: 50.0,
                    amplitude: 0.05,
                    harmonics: 3,
                },
                flow_noise: FlowNoiseConfig {
                    density: 2.0e-3,
                    corner_hz: 3_000.0,
                },
                bearing_noise_density: 5.0e-4,
            }),
            Realism::Engine => Some(EnvironmentConfig {
                path: PathConfig {
                    gain: 0.25,
                    modes: vec![
                        mode(1_800.0, 0.04, 4.0),
                        mode(3_600.0, 0.03, 6.0),
                        mode(5_400.0, 0.035, 5.0),
                        mode(8_000.0, 0.04, 8.0),
                    ],
                    scatter: 0.25,
                    seed: 0,
                },
                // 37 HP blades (5.3 kHz at 700 rad/s, inside the envelope
                // band), 29 LP blades, the 41-tooth gear (4.6 kHz).
                tones: vec![
                    tone(RotorName::Hp, 37.0, 4.0, 0.3, 0.2),
                    tone(RotorName::Lp, 29.0, 1.5, 0.2, 0.2),
                    tone(RotorName::Lp, 41.0, 3.0, 0.4, 0.1),
                ],
                hum: HumConfig {
                    frequency_hz: 50.0,
                    amplitude: 0.2,
                    harmonics: 5,
                },
                flow_noise: FlowNoiseConfig {
                    density: 1.0e-2,
                    corner_hz: 2_000.0,
                },
                bearing_noise_density: 2.0e-3,
            }),
        }
    }

    /// The drive's speed fluctuation of the level, relative RMS
    /// (`drive.speed_fluctuation` where the rig file leaves it at 0): a
    /// speed-controlled drive holds 0.1–0.5 %; at 0.2 % fi wanders by
    /// 0.27 Hz RMS, a bin of a 4 s record.
    pub fn speed_fluctuation(self) -> f64 {
        match self {
            Realism::Paper => 0.0,
            Realism::Lab => 0.001,
            Realism::Engine => 0.002,
        }
    }

    /// The unloaded bearing's mean slip of the level (`bearing.mean_slip`
    /// where the rig file leaves it at 0): it falls with the load, so that
    /// the lines sit 0.5–3 % below their kinematic values over the speed
    /// range (PHYSICS.md §3, "Slip").
    pub fn mean_slip(self) -> f64 {
        match self {
            Realism::Paper => 0.0,
            Realism::Lab | Realism::Engine => 0.03,
        }
    }

    /// The keyphasors' RMS timing jitter of the level, s
    /// (`sensors.keyphasor.timing_jitter_s` where the rig file leaves it
    /// at 0; `crate::sensors::keyphasor`).
    pub fn keyphasor_jitter_s(self) -> f64 {
        match self {
            Realism::Paper => 0.0,
            Realism::Lab => 1.0e-6,
            Realism::Engine => 3.0e-6,
        }
    }

    /// The cage slip of the level (`bearing.slip` where the rig file leaves
    /// it at 0).
    pub fn slip(self) -> f64 {
        match self {
            Realism::Paper => 0.0,
            Realism::Lab => 0.005,
            Realism::Engine => 0.01,
        }
    }
}
