//! Validation of the commands a peer can send to the rig (speed, dampers,
//! defect). A refused command names the offending value and the rule, and
//! leaves the rig unchanged; an accepted one is applied between steps.

use crate::config::{DefectParams, RigConfig, DAMPER_NAMES};
use crate::model::bearing::DefectProfile;
use crate::model::DOF;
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
    /// A ramp rate that is zero or negative.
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
    /// Switching a damper on while its journal is beyond the damper's
    /// eccentricity limit: the journal would start inside the wall, and the
    /// model's wall regime (film held at the limit plus a stiff contact) is
    /// not stable for RK4 at the usual steps from such a start.
    #[error(
        "SFD enable: the journal at {support} is at eccentricity ratio {ratio:.3}, beyond dampers.wall.eccentricity_limit = {limit}; switching that damper on now would start it inside the wall: refused (switch it on at a speed where the orbit is smaller)"
    )]
    JournalOutsideClearance {
        /// The damper position (`lp-front` …).
        support: &'static str,
        /// The journal's e / cl now.
        ratio: f64,
        /// The configured limit.
        limit: f64,
    },
    /// A defect command whose geometry breaks a configuration rule.
    #[error("defect command: {message}")]
    Defect {
        /// The configuration rule's message (field, value, rule).
        message: String,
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

/// An accepted speed command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedCommand {
    /// LP target speed, rad/s.
    pub target_lp_speed: f64,
    /// LP ramp rate, rad/s².
    pub ramp_rate: f64,
    /// New HP/LP speed ratio, or `None` to keep the current one.
    pub speed_ratio: Option<f64>,
}

impl SpeedCommand {
    /// Check a requested target (rad/s), ramp rate (rad/s²) and speed ratio
    /// (0 = keep) against the configuration's drive limits.
    pub fn validate(
        target_lp_speed: f64,
        ramp_rate: f64,
        speed_ratio: f64,
        config: &RigConfig,
    ) -> Result<Self, CommandError> {
        let not_finite = |field, value| CommandError::NotFinite {
            command: "speed command",
            field,
            value,
        };
        if !target_lp_speed.is_finite() {
            return Err(not_finite("target_lp_speed_rad_s", target_lp_speed));
        }
        if !ramp_rate.is_finite() {
            return Err(not_finite("ramp_rate_rad_s2", ramp_rate));
        }
        if !speed_ratio.is_finite() {
            return Err(not_finite("speed_ratio", speed_ratio));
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
        if ramp_rate <= 0.0 {
            return Err(CommandError::RampNotPositive { value: ramp_rate });
        }
        if ramp_rate > d.max_ramp_rate {
            return Err(CommandError::RampAboveMax {
                value: ramp_rate,
                max: d.max_ramp_rate,
            });
        }
        if speed_ratio < 0.0 {
            return Err(CommandError::RatioNotPositive { value: speed_ratio });
        }
        if speed_ratio > d.max_speed_ratio {
            return Err(CommandError::RatioAboveMax {
                value: speed_ratio,
                max: d.max_speed_ratio,
            });
        }
        Ok(Self {
            target_lp_speed,
            ramp_rate,
            speed_ratio: (speed_ratio > 0.0).then_some(speed_ratio),
        })
    }

    /// Start the ramp now (between steps): angles and speeds stay continuous.
    pub fn apply(&self, sim: &mut Simulation) {
        let t = sim.time();
        sim.drive
            .command(t, self.target_lp_speed, self.ramp_rate, self.speed_ratio);
    }
}

/// An accepted damper switch: the wanted state of each damper, in support
/// order (LP front, LP rear, HP front).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SfdSwitch {
    /// On (true) or off, per support.
    pub enabled: [bool; 3],
}

impl SfdSwitch {
    /// Check that every damper to be switched on has its journal inside the
    /// damper's eccentricity limit now (a damper that is off has no wall in
    /// the model, so near a resonance the journal may be beyond it).
    /// Switching off is always accepted.
    pub fn validate(enabled: [bool; 3], sim: &Simulation) -> Result<Self, CommandError> {
        let config = &sim.rig.config;
        let limit = config.dampers.wall.eccentricity_limit;
        let q = &sim.state()[..DOF];
        let on = sim.rig.dampers_on();
        for (i, params) in config.dampers.by_support().iter().enumerate() {
            if enabled[i] && !on[i] {
                let (x, y) = sim.rig.supports[i].point.of(q);
                let ratio = x.hypot(y) / params.clearance;
                if !ratio.is_finite() {
                    return Err(CommandError::NotFinite {
                        command: "SFD enable",
                        field: "journal eccentricity ratio",
                        value: ratio,
                    });
                }
                if ratio > limit {
                    return Err(CommandError::JournalOutsideClearance {
                        support: DAMPER_NAMES[i],
                        ratio,
                        limit,
                    });
                }
            }
        }
        Ok(Self { enabled })
    }

    /// Switch the dampers (between steps).
    pub fn apply(&self, sim: &mut Simulation) {
        for (i, &on) in self.enabled.iter().enumerate() {
            if sim.rig.dampers_on()[i] != on {
                sim.rig.set_damper(i, on);
            }
        }
    }
}

/// An accepted change of the inner-ring defect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefectChange {
    /// The new defect.
    pub defect: DefectParams,
}

impl DefectChange {
    /// Check a new defect against the configuration's rules (depth, length
    /// shorter than the ring, finite angle). With `present` false the other
    /// values are kept from the current configuration.
    pub fn validate(
        present: bool,
        depth: f64,
        length: f64,
        initial_angle: f64,
        config: &RigConfig,
    ) -> Result<Self, CommandError> {
        let defect = if present {
            DefectParams {
                present,
                depth,
                length,
                initial_angle,
            }
        } else {
            DefectParams {
                present,
                ..config.defect
            }
        };
        let mut trial = config.clone();
        trial.defect = defect;
        trial
            .validate("defect command")
            .map_err(|e| CommandError::Defect {
                message: e.to_string(),
            })?;
        Ok(Self { defect })
    }

    /// Replace the bearing's defect (between steps).
    pub fn apply(&self, sim: &mut Simulation) {
        let ri = sim.rig.config.bearing.inner_radius;
        sim.rig
            .set_defect(DefectProfile::from_params(&self.defect, ri));
    }
}
