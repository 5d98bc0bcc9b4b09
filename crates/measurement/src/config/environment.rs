//! `realism: paper | lab | engine` and the signal environment it selects
//! (README "Realism levels"): what lies between the bearing and a housing
//! accelerometer besides the rig's own dynamics — a transfer path, tonal
//! sources at orders of the rotor speeds, electrical hum and broadband flow
//! noise — and the cage slip and drive-speed fluctuation of the level.

use super::sensors::ResonanceConfig;
use serde::{Deserialize, Serialize};

/// How much of a real machine's signal environment the rig adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Realism {
    /// The papers' physics and the sensor chain as they are (the default):
    /// nothing added, output unchanged to the byte.
    #[default]
    Paper,
    /// A laboratory rig: a short transfer path, mild hum, a gear-mesh tone,
    /// some flow noise, 0.5 % slip.
    Lab,
    /// An engine casing: a long, lossy transfer path with two casing modes,
    /// blade-passing and gear-mesh tones, hum, strong flow noise, 1 % slip.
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

/// A tone at an order of a rotor's speed (blade passing, gear mesh):
/// amplitude·sin(order·φ + phase of the channel), m/s².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToneConfig {
    /// The rotor.
    pub rotor: RotorName,
    /// The order (e.g. the blade count).
    pub order: f64,
    /// Amplitude at the housing, m/s².
    pub amplitude: f64,
}

/// Mains hum picked up by the cables: the fundamental and its harmonics,
/// the k-th at amplitude/k.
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

/// The path from the bearing to each housing accelerometer: a gain (the
/// joints' and the distance's loss) and casing modes in cascade, each a
/// transmissibility of unit gain at DC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathConfig {
    /// Gain of the path at DC (≤ 1: it attenuates).
    pub gain: f64,
    /// Casing modes on the way.
    pub modes: Vec<ResonanceConfig>,
}

/// Everything a realism level adds to the housing accelerometers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentConfig {
    /// Bearing to housing.
    pub path: PathConfig,
    /// Tonal sources.
    pub tones: Vec<ToneConfig>,
    /// Electrical hum.
    pub hum: HumConfig,
    /// Broadband flow noise at the housings, (m/s²)/√Hz one-sided.
    pub flow_noise_density: f64,
}

impl Realism {
    /// The documented defaults of the level (`None` for `paper`).
    pub fn environment(self) -> Option<EnvironmentConfig> {
        let mode = |frequency_hz, damping_ratio| ResonanceConfig {
            enabled: true,
            frequency_hz,
            damping_ratio,
        };
        match self {
            Realism::Paper => None,
            Realism::Lab => Some(EnvironmentConfig {
                path: PathConfig {
                    gain: 0.7,
                    modes: vec![mode(3_200.0, 0.05)],
                },
                // A 41-tooth gear on the LP drive shaft.
                tones: vec![ToneConfig {
                    rotor: RotorName::Lp,
                    order: 41.0,
                    amplitude: 0.2,
                }],
                hum: HumConfig {
                    frequency_hz: 50.0,
                    amplitude: 0.05,
                    harmonics: 3,
                },
                flow_noise_density: 2.0e-3,
            }),
            Realism::Engine => Some(EnvironmentConfig {
                path: PathConfig {
                    gain: 0.25,
                    modes: vec![mode(2_500.0, 0.04), mode(7_000.0, 0.05)],
                },
                // 37 HP blades (5.3 kHz at 700 rad/s, inside the envelope
                // band), 29 LP blades, the 41-tooth gear.
                tones: vec![
                    ToneConfig {
                        rotor: RotorName::Hp,
                        order: 37.0,
                        amplitude: 0.5,
                    },
                    ToneConfig {
                        rotor: RotorName::Lp,
                        order: 29.0,
                        amplitude: 1.5,
                    },
                    ToneConfig {
                        rotor: RotorName::Lp,
                        order: 41.0,
                        amplitude: 0.5,
                    },
                ],
                hum: HumConfig {
                    frequency_hz: 50.0,
                    amplitude: 0.2,
                    harmonics: 5,
                },
                flow_noise_density: 1.0e-2,
            }),
        }
    }

    /// The drive's speed fluctuation of the level, relative RMS
    /// (`drive.speed_fluctuation` where the rig file leaves it at 0).
    pub fn speed_fluctuation(self) -> f64 {
        match self {
            Realism::Paper => 0.0,
            Realism::Lab => 0.0005,
            Realism::Engine => 0.001,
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
