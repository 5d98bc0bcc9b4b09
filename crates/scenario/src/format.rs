//! The scenario file's format: what a parsed scenario holds (its speed
//! segments, its events and what they do) and the shipped examples.

use crate::degradation::Degradation;
use rotor_model::config::{DefectLocation, Supports};
use rotor_model::positions::{PerSupport, Positioned, POSITIONS};
use serde::Deserialize;
use std::path::PathBuf;

/// The scenarios shipped in `config/scenarios/`, by name.
pub const BUILTIN_SCENARIOS: [(&str, &str); 7] = [
    (
        "runup",
        include_str!("../../../config/scenarios/runup.yaml"),
    ),
    (
        "fault_onset",
        include_str!("../../../config/scenarios/fault_onset.yaml"),
    ),
    (
        "sfd_switching",
        include_str!("../../../config/scenarios/sfd_switching.yaml"),
    ),
    (
        "sfd_on_at_resonance",
        include_str!("../../../config/scenarios/sfd_on_at_resonance.yaml"),
    ),
    (
        "runup_15pct",
        include_str!("../../../config/scenarios/runup_15pct.yaml"),
    ),
    (
        "coastdown_15pct",
        include_str!("../../../config/scenarios/coastdown_15pct.yaml"),
    ),
    (
        "run_to_failure",
        include_str!("../../../config/scenarios/run_to_failure.yaml"),
    ),
];

/// The longest scenario (and campaign job): one hour of simulated time.
/// A recorded second is 3.3 MB of bag (the sample blocks at 25.6 kHz),
/// so an hour is a 12 GB bag: beyond that a typo (`duration: 1e9`) is far
/// likelier than an intent, and a longer run is a campaign of shorter jobs.
pub const MAX_DURATION_S: f64 = 3600.0;

/// The most speed segments, and the most events, a scenario holds: 256
/// each. Every item's line is found by reading the document again
/// (`locate.rs`), so parsing grows as the square of the count: 10 000
/// events took about 10 minutes, 256 well under a second.
pub const MAX_SCRIPT_ITEMS: usize = 256;

/// One speed segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedSegment {
    /// Go to `speed` at once (angles continuous) and stay `duration` s.
    Hold {
        /// LP speed, rad/s.
        speed: f64,
        /// How long, s.
        duration: f64,
        /// New HP/LP speed ratio, if any.
        ratio: Option<f64>,
    },
    /// Ramp at `rate` to `target`; lasts |target − speed before|/rate.
    Ramp {
        /// LP target, rad/s.
        target: f64,
        /// LP rate, rad/s².
        rate: f64,
        /// New HP/LP speed ratio, if any.
        ratio: Option<f64>,
    },
    /// Keep the present speed for `duration` s.
    Dwell {
        /// How long, s.
        duration: f64,
    },
}

/// A segment and its line in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// What it does.
    pub kind: SpeedSegment,
    /// 1-based line.
    pub line: usize,
}

/// Switch the named dampers on or off (by support position:
/// `rotor_model::positions`); unnamed ones stay as they are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(from = "Positioned<bool>")]
pub struct SfdSwitch {
    /// The wanted state of each row of the position table.
    pub by_position: [Option<bool>; POSITIONS.len()],
}

impl From<Positioned<bool>> for SfdSwitch {
    fn from(named: Positioned<bool>) -> Self {
        let mut by_position = [None; POSITIONS.len()];
        for (row, p) in by_position.iter_mut().zip(&POSITIONS) {
            *row = named.get(p.name).copied();
        }
        Self { by_position }
    }
}

impl SfdSwitch {
    /// In the support order of a rig with `supports`; `Err(name)` for a
    /// named damper at a position the rig does not have.
    pub fn by_support(
        &self,
        supports: &Supports,
    ) -> Result<PerSupport<Option<bool>>, &'static str> {
        for (wanted, p) in self.by_position.iter().zip(&POSITIONS) {
            if wanted.is_some() && supports.get(p.name).is_none() {
                return Err(p.name);
            }
        }
        Ok(supports
            .positions()
            .map(|p| {
                let row = POSITIONS.iter().position(|q| q.name == p.name);
                row.and_then(|r| self.by_position[r])
            })
            .collect())
    }
}

/// Insert, change or remove the defect; fields left out keep their values.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectChange {
    /// Whether a defect is there from then on.
    pub present: bool,
    /// Depth δe, m.
    pub depth: Option<f64>,
    /// Arc length le, m.
    pub length: Option<f64>,
    /// Angle φe of the leading edge relative to the zero of the rotor
    /// whose ring carries it (for a roller defect, the spot's angle on
    /// roller 1), rad.
    pub initial_angle: Option<f64>,
    /// Where it sits: `inner`, `outer` or `roller`.
    pub location: Option<DefectLocation>,
}

/// Linear growth of the defect from the event on.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectGrowth {
    /// Depth rate, m/s (≥ 0).
    #[serde(default)]
    pub depth_rate: f64,
    /// Depth at which the growth stops, m (needed with a depth rate).
    pub until_depth: Option<f64>,
    /// Length rate, m/s (≥ 0).
    #[serde(default)]
    pub length_rate: f64,
    /// Length at which the growth stops, m (needed with a length rate).
    pub until_length: Option<f64>,
}

/// What an event does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Switch dampers.
    Sfd(SfdSwitch),
    /// Change the defect.
    Defect(DefectChange),
    /// Grow the defect.
    DefectGrowth(DefectGrowth),
    /// Play a life to failure as snapshots of the defect.
    Degradation(Degradation),
    /// Set the bearing surfaces' RMS roughness relative to new.
    Roughness(f64),
}

/// An action at a simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Scenario time, s (from the start of the scenario).
    pub at: f64,
    /// What happens.
    pub action: Action,
    /// 1-based line.
    pub line: usize,
}

/// A parsed, self-consistent scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Where it came from (a path or `scenario NAME`), for messages.
    pub source: String,
    /// Free text.
    pub description: Option<String>,
    /// The rig to run on, if the file names one (a preset or a path).
    pub rig: Option<String>,
    /// Overrides of the rig, in file order, as (dotted key, YAML value).
    pub set: Vec<(String, String)>,
    /// Simulated seconds the scenario runs.
    pub duration: f64,
    /// The speed program.
    pub speed: Vec<Segment>,
    /// The events, in time order.
    pub events: Vec<Event>,
    pub(crate) base_dir: Option<PathBuf>,
    pub(crate) rig_line: usize,
    pub(crate) set_lines: Vec<usize>,
    pub(crate) duration_line: usize,
}
