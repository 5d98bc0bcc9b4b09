//! Scripted runs: a YAML file that sets the rig, scripts the speed as a
//! chain of segments and schedules damper switching and defect onset and
//! growth at given simulated times.
//!
//! ```yaml
//! description: fault onset at constant speed
//! rig: defect              # optional: a preset name or a rig file (relative to this file)
//! set:                     # optional overrides of the rig, dotted keys as with --set
//!   defect.present: false
//! duration: 4.0            # s of simulated time
//! speed:                   # segments, one after the other from t = 0
//!   - { hold: 700.0, for: 1.0 }      # go to 700 rad/s at once (angle continuous), stay 1 s
//!   - { ramp: 800.0, rate: 50.0 }    # ramp at 50 rad/s² to 800 rad/s (here 2 s), then hold
//!   - { dwell: 1.0 }                 # stay at the present speed 1 s
//! events:                  # at simulated times, in time order
//!   - { at: 0.5, sfd: { hp_front: true } }          # switch dampers (the ones named)
//!   - { at: 1.0, defect: { present: true, depth: 20.0e-6, length: 10.0e-3 } }
//!   - { at: 2.0, defect_growth: { depth_rate: 5.0e-6, until_depth: 30.0e-6 } }
//! ```
//!
//! LP speeds are in rad/s, rates in rad/s²; `hold` and `ramp` take an
//! optional `ratio` (the HP/LP speed ratio from then on). The speed before
//! the first segment, and after the last, is whatever the rig holds. A
//! `defect` event names `present` and any of `depth` (m), `length` (m),
//! `initial_angle` (φe, rad, the leading edge's angle on its ring relative
//! to that rotor's zero), `location` (`inner`, `outer`, `roller`;
//! PHYSICS.md §3): fields left out keep their values. A
//! `defect_growth` makes the depth (`depth_rate`, m/s, up to `until_depth`)
//! and/or the length (`length_rate`, `until_length`) grow linearly from
//! then on; a later `defect` event ends it. A `roughness` event sets the
//! bearing surfaces' RMS roughness relative to new (0 < ρ ≤
//! `MAX_BEARING_ROUGHNESS`; it scales the healthy bearing's broadband
//! noise). A `degradation` plays a life
//! to failure from then on as `snapshots` snapshots of `snapshot_s` s each
//! (the defect absent, then appearing and growing at random through the
//! stable, onset and accelerating phases, the surfaces roughening with
//! it: [`Degradation`]); the truth then carries where each snapshot
//! stands in the life and the roughness then ([`LifeTruth`]).
//!
//! [`Scenario::from_yaml_str`] refuses a malformed file, and
//! [`Scenario::check`] (and [`ScenarioRunner::new`], which runs the same
//! checks from the simulation's present speed) a script the rig cannot run (a speed above `drive.max_lp_speed`, a rate above
//! `drive.max_ramp_rate`, growth without a defect …), before anything runs;
//! every error names the file, the line and the reason.
//!
//! May import `rotor_model` and nothing else of the rig, and no DDS, async,
//! plotting or CLI crate.
#![warn(missing_docs)]

mod degradation;
mod format;
mod locate;
mod parse;
mod plan;
mod resolve;
mod runner;
mod truth;

pub use degradation::{Degradation, LifeTruth, Snapshot, MAX_SNAPSHOTS, ONSET_PHASE_SHARE};
pub use format::{
    Action, DefectChange, DefectGrowth, Event, Scenario, Segment, SfdSwitch, SpeedSegment,
    BUILTIN_SCENARIOS, MAX_DURATION_S, MAX_SCRIPT_ITEMS,
};
pub use locate::{line_of, Seg};
pub(crate) use plan::grown;
pub use runner::{Planned, ScenarioRunner, TimedCommand};
pub use truth::GroundTruth;

use rotor_model::config::ConfigError;

/// A scenario that cannot be read or run, naming the file, the line and the
/// reason.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not YAML, or not a scenario (unknown key, wrong type, missing field).
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file (or built-in name).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// Well-formed, but breaks a rule.
    #[error("{file}:{line}: {reason}")]
    Invalid {
        /// The file (or built-in name).
        file: String,
        /// 1-based line of the offending item.
        line: usize,
        /// The rule and the offending values.
        reason: String,
    },
    /// The rig it names, or an override it sets, is refused.
    #[error("{file}:{line}: {source}")]
    Rig {
        /// The scenario file (or built-in name).
        file: String,
        /// 1-based line of `rig:` or of the offending `set:` entry.
        line: usize,
        /// The configuration's own error.
        source: Box<ConfigError>,
    },
    /// No built-in scenario of that name and no such file.
    #[error("unknown scenario `{name}` (built in: runup, fault_onset, sfd_switching, sfd_on_at_resonance; or a path)")]
    Unknown {
        /// The name asked for.
        name: String,
    },
}
