//! The one command type of the rig ([`Command`]: speed, dampers, defect,
//! bearing roughness)
//! and its one validation. A peer's message, a parameter set and a
//! scenario's event all become a `Command`, are judged by the same rules
//! ([`Command::check`] against the rig, [`Command::validate`] against the
//! plant's present state) and change the plant through the same
//! [`Command::apply_to`]. A refused command names the offending value and
//! the rule, and leaves the plant unchanged.

use crate::bearing::DefectProfile;
use crate::config::{DefectLocation, DefectParams, RigConfig};
use crate::positions::PerSupport;
use crate::sim::Simulation;

/// Why a command was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// A number is NaN or infinite.
    #[error("{command}: {field} = {value} is not finite")]
    NotFinite {
        /// The command kind.
        command: &'static str,
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A negative target speed.
    #[error("speed command: target_lp_speed_rad_s = {value} rad/s is negative")]
    NegativeSpeed {
        /// The target asked for.
        value: f64,
    },
    /// A target above the configured maximum.
    #[error(
        "speed command: target_lp_speed_rad_s = {value} rad/s is above drive.max_lp_speed = {max} rad/s"
    )]
    SpeedAboveMax {
        /// The target asked for.
        value: f64,
        /// drive.max_lp_speed.
        max: f64,
    },
    /// A ramp rate that is zero or negative (a step in speed is
    /// [`Ramp::Step`], which no message can ask for).
    #[error("speed command: ramp_rate_rad_s2 = {value} rad/s^2 must be > 0")]
    RampNotPositive {
        /// The rate asked for.
        value: f64,
    },
    /// A ramp rate above the configured maximum.
    #[error(
        "speed command: ramp_rate_rad_s2 = {value} rad/s^2 is above drive.max_ramp_rate = {max} rad/s^2"
    )]
    RampAboveMax {
        /// The rate asked for.
        value: f64,
        /// drive.max_ramp_rate.
        max: f64,
    },
    /// A negative speed ratio (0 means: keep the current one).
    #[error("speed command: speed_ratio = {value} must be 0 (keep the current ratio) or > 0")]
    RatioNotPositive {
        /// The ratio asked for.
        value: f64,
    },
    /// A speed ratio above the configured maximum.
    #[error("speed command: speed_ratio = {value} is above drive.max_speed_ratio = {max}")]
    RatioAboveMax {
        /// The ratio asked for.
        value: f64,
        /// drive.max_speed_ratio.
        max: f64,
    },
    /// A defect command whose geometry breaks a configuration rule.
    #[error("{message}")]
    Defect {
        /// The configuration rule's message, which names the defect
        /// command as its source (field, value, rule).
        message: String,
    },
    /// A damper command with another number of entries than the rig has
    /// supports.
    #[error("SFD enable: {given} entries for a rig with {supports} supports (one per support, in support order)")]
    DamperCount {
        /// Entries given.
        given: usize,
        /// The rig's supports.
        supports: usize,
    },
    /// A roughness outside (0, [`MAX_BEARING_ROUGHNESS`]].
    #[error("roughness command: roughness = {value} (relative to new) must be finite, > 0 and <= {MAX_BEARING_ROUGHNESS}")]
    RoughnessOutOfRange {
        /// The roughness asked for.
        value: f64,
    },
    /// A message that could not be read as its type (wrong shape).
    #[error("{topic}: malformed message refused: {message}")]
    Malformed {
        /// Where it came from.
        topic: String,
        /// What the reader said.
        message: String,
    },
}

/// The largest bearing roughness relative to new a command may set: a
/// raceway worn from Ra 0.05 µm to 5 µm, past any bearing still running.
pub const MAX_BEARING_ROUGHNESS: f64 = 100.0;

/// How a speed command reaches its target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ramp {
    /// A linear ramp at this LP rate, rad/s² (> 0; the HP rotor ramps at
    /// λ times it).
    Rate(f64),
    /// At once, angles continuous (a scenario's `hold`).
    Step,
}

/// What a peer, a parameter set or a scenario asks of the rig.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Drive the LP rotor toward `target_lp_speed` (rad/s); the HP rotor
    /// follows at the speed ratio.
    Speed {
        /// LP target speed, rad/s.
        target_lp_speed: f64,
        /// How to get there.
        ramp: Ramp,
        /// New HP/LP speed ratio, or `None` to keep the present one.
        speed_ratio: Option<f64>,
    },
    /// Switch the dampers, one entry per support in support order
    /// (`None`: leave as it is).
    Dampers(PerSupport<Option<bool>>),
    /// Set the bearing's first defect, at any location (`present: false`
    /// removes it).
    Defect(DefectParams),
    /// Set the bearing surfaces' RMS roughness relative to new (1 new),
    /// which scales the healthy bearing's own broadband noise.
    Roughness(f64),
}

impl Command {
    /// A speed command as a message gives it: `speed_ratio` 0 keeps the
    /// present ratio.
    pub fn speed(target_lp_speed: f64, ramp_rate: f64, speed_ratio: f64) -> Self {
        Command::Speed {
            target_lp_speed,
            ramp: Ramp::Rate(ramp_rate),
            speed_ratio: (speed_ratio != 0.0).then_some(speed_ratio),
        }
    }

    /// Every damper's wanted state, in support order.
    pub fn dampers(enabled: &[bool]) -> Self {
        Command::Dampers(enabled.iter().map(|&b| Some(b)).collect())
    }

    /// An inner-ring defect command as a message gives it: with `present`
    /// false the other values are kept from `current`.
    pub fn defect(
        present: bool,
        depth: f64,
        length: f64,
        initial_angle: f64,
        current: &DefectParams,
    ) -> Self {
        let geometry = DefectParams {
            present,
            depth,
            length,
            initial_angle,
            location: DefectLocation::Inner,
            waviness: 0,
        };
        Self::defect_at(geometry, current)
    }

    /// A defect command at any location: `wanted` as given when present;
    /// with `present` false the other values are kept from `current`.
    pub fn defect_at(wanted: DefectParams, current: &DefectParams) -> Self {
        Command::Defect(if wanted.present {
            wanted
        } else {
            DefectParams {
                present: false,
                ..*current
            }
        })
    }

    /// The name of the command kind, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Command::Speed { .. } => "speed command",
            Command::Dampers(_) => "SFD enable",
            Command::Defect(_) => "defect command",
            Command::Roughness(_) => "roughness command",
        }
    }

    /// The rules that depend on the rig only: finite numbers, the drive's
    /// limits, the defect's geometry. A scenario is checked by these before
    /// it runs.
    pub fn check(&self, config: &RigConfig) -> Result<(), CommandError> {
        match *self {
            Command::Speed {
                target_lp_speed,
                ramp,
                speed_ratio,
            } => check_speed(target_lp_speed, ramp, speed_ratio, config),
            Command::Dampers(wanted) => {
                let supports = config.supports.len();
                if wanted.len() == supports {
                    Ok(())
                } else {
                    Err(CommandError::DamperCount {
                        given: wanted.len(),
                        supports,
                    })
                }
            }
            Command::Defect(defect) => {
                defect
                    .check(&config.bearing, "defect command")
                    .map_err(|e| CommandError::Defect {
                        message: e.to_string(),
                    })
            }
            Command::Roughness(value) => {
                if value.is_finite() && value > 0.0 && value <= MAX_BEARING_ROUGHNESS {
                    Ok(())
                } else {
                    Err(CommandError::RoughnessOutOfRange { value })
                }
            }
        }
    }

    /// [`Self::check`] against the plant's rig. No rule depends on the
    /// plant's present state: dampers switch at any orbit (PHYSICS.md §8.2).
    pub fn validate(&self, sim: &Simulation) -> Result<(), CommandError> {
        self.check(&sim.rig().config)
    }

    /// Validate, then change the plant (between steps): the one path by
    /// which anything changes the rig's condition.
    pub fn apply_to(&self, sim: &mut Simulation) -> Result<(), CommandError> {
        self.validate(sim)?;
        match *self {
            Command::Speed {
                target_lp_speed,
                ramp,
                speed_ratio,
            } => {
                let rate = match ramp {
                    Ramp::Rate(r) => r,
                    Ramp::Step => 0.0,
                };
                let t = sim.time();
                sim.drive.command(t, target_lp_speed, rate, speed_ratio);
            }
            Command::Dampers(wanted) => {
                let mut on = sim.dampers_on();
                for (now, want) in on.iter_mut().zip(wanted.iter()) {
                    *now = want.unwrap_or(*now);
                }
                sim.set_dampers(on);
            }
            Command::Defect(params) => {
                let bearing = sim.rig().config.bearing;
                sim.set_defect(DefectProfile::from_params(&params, &bearing));
            }
            Command::Roughness(value) => sim.set_bearing_roughness(value),
        }
        Ok(())
    }
}

fn check_speed(
    target_lp_speed: f64,
    ramp: Ramp,
    speed_ratio: Option<f64>,
    config: &RigConfig,
) -> Result<(), CommandError> {
    let not_finite = |field, value| CommandError::NotFinite {
        command: "speed command",
        field,
        value,
    };
    if !target_lp_speed.is_finite() {
        return Err(not_finite("target_lp_speed_rad_s", target_lp_speed));
    }
    let d = &config.drive;
    if target_lp_speed < 0.0 {
        return Err(CommandError::NegativeSpeed {
            value: target_lp_speed,
        });
    }
    if target_lp_speed > d.max_lp_speed {
        return Err(CommandError::SpeedAboveMax {
            value: target_lp_speed,
            max: d.max_lp_speed,
        });
    }
    if let Ramp::Rate(rate) = ramp {
        if !rate.is_finite() {
            return Err(not_finite("ramp_rate_rad_s2", rate));
        }
        if rate <= 0.0 {
            return Err(CommandError::RampNotPositive { value: rate });
        }
        if rate > d.max_ramp_rate {
            return Err(CommandError::RampAboveMax {
                value: rate,
                max: d.max_ramp_rate,
            });
        }
    }
    if let Some(ratio) = speed_ratio {
        if !ratio.is_finite() {
            return Err(not_finite("speed_ratio", ratio));
        }
        if ratio <= 0.0 {
            return Err(CommandError::RatioNotPositive { value: ratio });
        }
        if ratio > d.max_speed_ratio {
            return Err(CommandError::RatioAboveMax {
                value: ratio,
                max: d.max_speed_ratio,
            });
        }
    }
    Ok(())
}
