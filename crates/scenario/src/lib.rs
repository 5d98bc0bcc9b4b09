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
//! then on; a later `defect` event ends it.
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

mod locate;
mod runner;
mod truth;

pub use locate::{line_of, Seg};
pub use runner::{Planned, ScenarioRunner, TimedCommand};
pub use truth::GroundTruth;

use rotor_model::command::{Command, Ramp};
use rotor_model::config::{
    ConfigError, DefectLocation, DefectParams, RigConfig, Supports, PRESETS,
};
use rotor_model::positions::{PerSupport, Positioned, POSITIONS};
use serde::Deserialize;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// The scenarios shipped in `config/scenarios/`, by name.
pub const BUILTIN_SCENARIOS: [(&str, &str); 4] = [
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
];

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
    base_dir: Option<PathBuf>,
    rig_line: usize,
    set_lines: Vec<usize>,
    duration_line: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    rig: Option<String>,
    #[serde(default)]
    set: serde_yaml::Mapping,
    duration: f64,
    #[serde(default)]
    speed: Vec<RawSegment>,
    #[serde(default)]
    events: Vec<RawEvent>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSegment {
    hold: Option<f64>,
    ramp: Option<f64>,
    dwell: Option<f64>,
    rate: Option<f64>,
    #[serde(rename = "for")]
    for_s: Option<f64>,
    ratio: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvent {
    at: f64,
    sfd: Option<SfdSwitch>,
    defect: Option<DefectChange>,
    defect_growth: Option<DefectGrowth>,
}

/// Builds errors for one source text.
struct Errors<'a> {
    file: &'a str,
}

impl Errors<'_> {
    fn invalid(&self, line: usize, reason: String) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_string(),
            line,
            reason,
        }
    }
}

fn syntax(file: &str, e: &serde_yaml::Error) -> ScenarioError {
    let (line, column) = e
        .location()
        .map_or((1, 1), |l| (l.line().max(1), l.column().max(1)));
    let mut message = e.to_string();
    let suffix = format!(" at line {line} column {column}");
    if let Some(stripped) = message.strip_suffix(&suffix) {
        message = stripped.to_string();
    }
    ScenarioError::Syntax {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

fn finite_non_negative(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}

fn finite_positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl Scenario {
    /// Parse and check a scenario text; `source` names it in messages.
    /// Relative rig paths resolve against the working directory.
    pub fn from_yaml_str(text: &str, source: &str) -> Result<Self, ScenarioError> {
        Self::parse(text, source, None)
    }

    /// Read, parse and check a scenario file. A relative `rig:` path
    /// resolves against the file's folder.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            file: file.clone(),
            source,
        })?;
        Self::parse(&text, &file, path.parent().map(Path::to_path_buf))
    }

    /// A built-in scenario by name (see [`BUILTIN_SCENARIOS`]), or else a
    /// file.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some((name, text)) = BUILTIN_SCENARIOS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_yaml_str(text, &format!("scenario {name}"));
        }
        let path = Path::new(name_or_path);
        let looks_like_a_path = name_or_path.contains(['/', '\\', '.']);
        if path.exists() || looks_like_a_path {
            Self::from_file(path)
        } else {
            Err(ScenarioError::Unknown {
                name: name_or_path.to_string(),
            })
        }
    }

    fn parse(text: &str, file: &str, base_dir: Option<PathBuf>) -> Result<Self, ScenarioError> {
        let raw: RawScenario = serde_yaml::from_str(text).map_err(|e| syntax(file, &e))?;
        let errors = Errors { file };
        let line = |path: &[Seg]| line_of(text, path).unwrap_or(1);

        let duration_line = line(&[Seg::Key("duration")]);
        if !finite_positive(raw.duration) {
            return Err(errors.invalid(
                duration_line,
                format!("`duration` = {} must be finite and > 0 s", raw.duration),
            ));
        }

        let mut set = Vec::with_capacity(raw.set.len());
        let mut set_lines = Vec::with_capacity(raw.set.len());
        for (key, value) in &raw.set {
            let key_line = match key.as_str() {
                Some(k) => line(&[Seg::Key("set"), Seg::Key(k)]),
                None => line(&[Seg::Key("set")]),
            };
            let Some(k) = key.as_str() else {
                return Err(errors.invalid(key_line, "`set` keys must be dotted names".into()));
            };
            if value.is_mapping() || value.is_sequence() {
                return Err(errors.invalid(
                    key_line,
                    format!("`set` `{k}` must be a single value, not a section or list"),
                ));
            }
            let raw_value = serde_yaml::to_string(value)
                .map_err(|e| syntax(file, &e))?
                .trim_end()
                .to_string();
            set.push((k.to_string(), raw_value));
            set_lines.push(key_line);
        }

        let mut speed = Vec::with_capacity(raw.speed.len());
        for (i, s) in raw.speed.iter().enumerate() {
            let at = line(&[Seg::Key("speed"), Seg::Index(i)]);
            speed.push(Segment {
                kind: segment(s, i, at, &errors)?,
                line: at,
            });
        }

        let mut events: Vec<Event> = Vec::with_capacity(raw.events.len());
        for (i, e) in raw.events.iter().enumerate() {
            let at_line = line(&[Seg::Key("events"), Seg::Index(i)]);
            let n = i + 1;
            if !finite_non_negative(e.at) {
                return Err(errors.invalid(
                    at_line,
                    format!("event {n}: `at` = {} must be finite and >= 0 s", e.at),
                ));
            }
            if e.at >= raw.duration {
                return Err(errors.invalid(
                    at_line,
                    format!(
                        "event {n}: `at` = {} s is not before the end of the scenario (`duration` = {} s)",
                        e.at, raw.duration
                    ),
                ));
            }
            if let Some(prev) = events.last() {
                if e.at < prev.at {
                    return Err(errors.invalid(
                        at_line,
                        format!(
                            "event {n}: `at` = {} s comes before the previous event's {} s (events must be in time order)",
                            e.at, prev.at
                        ),
                    ));
                }
            }
            let actions = [
                e.sfd.map(Action::Sfd),
                e.defect.map(Action::Defect),
                e.defect_growth.map(Action::DefectGrowth),
            ];
            let mut given = actions.iter().flatten();
            let (Some(&action), None) = (given.next(), given.next()) else {
                return Err(errors.invalid(
                    at_line,
                    format!("event {n}: needs exactly one of `sfd`, `defect`, `defect_growth`"),
                ));
            };
            events.push(Event {
                at: e.at,
                action,
                line: at_line,
            });
        }

        Ok(Self {
            source: file.to_string(),
            description: raw.description,
            rig: raw.rig,
            set,
            duration: raw.duration,
            speed,
            events,
            base_dir,
            rig_line: line(&[Seg::Key("rig")]),
            set_lines,
            duration_line,
        })
    }

    /// The physics of the rig the scenario names (`rig:`, relative to the
    /// scenario's folder), or else `default_rig`, with the scenario's `set:`
    /// overrides and then `extra`. A refusal names the line of `rig:` or of
    /// the offending `set:` entry.
    pub fn rig_config(
        &self,
        default_rig: &str,
        extra: &[(String, String)],
    ) -> Result<RigConfig, ScenarioError> {
        self.rig_with(default_rig, extra, RigConfig::load)
    }

    /// [`Self::rig_config`] with any loader of a preset name or path and
    /// overrides (e.g. one that reads the whole rig file, sensors and all).
    pub fn rig_with<T>(
        &self,
        default_rig: &str,
        extra: &[(String, String)],
        load: impl FnOnce(&str, &[(String, String)]) -> Result<T, ConfigError>,
    ) -> Result<T, ScenarioError> {
        let mut overrides = self.set.clone();
        overrides.extend_from_slice(extra);
        let (name, line) = match &self.rig {
            Some(r) => (r.as_str(), self.rig_line),
            None => (default_rig, 1),
        };
        let resolved = if PRESETS.contains(&name) || self.rig.is_none() {
            name.to_string()
        } else {
            match &self.base_dir {
                Some(dir) if Path::new(name).is_relative() => dir.join(name).display().to_string(),
                _ => name.to_string(),
            }
        };
        load(&resolved, &overrides).map_err(|source| {
            let line = match &source {
                ConfigError::Override { key, .. } => self
                    .set
                    .iter()
                    .position(|(k, _)| k == key)
                    .map_or(line, |i| self.set_lines[i]),
                _ => line,
            };
            ScenarioError::Rig {
                file: self.source.clone(),
                line,
                source: Box::new(source),
            }
        })
    }

    /// Check the scenario against the rig it will run on, with the LP rotor
    /// at `config.drive.initial_lp_speed` when it starts: the commands it
    /// will give, in time order (times from the scenario's start).
    pub fn check(&self, config: &RigConfig) -> Result<Vec<TimedCommand>, ScenarioError> {
        self.plan(config, config.drive.initial_lp_speed)
    }

    /// [`Self::check`] for a start at LP speed `start_speed` (rad/s).
    pub fn plan(
        &self,
        config: &RigConfig,
        start_speed: f64,
    ) -> Result<Vec<TimedCommand>, ScenarioError> {
        let errors = Errors { file: &self.source };
        let mut commands = Vec::new();

        let (mut t, mut speed) = (0.0, start_speed);
        for (i, seg) in self.speed.iter().enumerate() {
            let n = i + 1;
            match seg.kind {
                SpeedSegment::Hold {
                    speed: s,
                    duration,
                    ratio,
                } => {
                    let command = Command::Speed {
                        target_lp_speed: s,
                        ramp: Ramp::Step,
                        speed_ratio: ratio,
                    };
                    command.check(config).map_err(|e| {
                        errors.invalid(seg.line, format!("speed segment {n} (`hold`): {e}"))
                    })?;
                    commands.push(TimedCommand {
                        time: t,
                        command: Planned::Command(command),
                        line: seg.line,
                    });
                    t += duration;
                    speed = s;
                }
                SpeedSegment::Ramp {
                    target,
                    rate,
                    ratio,
                } => {
                    let command = Command::Speed {
                        target_lp_speed: target,
                        ramp: Ramp::Rate(rate),
                        speed_ratio: ratio,
                    };
                    command.check(config).map_err(|e| {
                        errors.invalid(seg.line, format!("speed segment {n} (`ramp`): {e}"))
                    })?;
                    commands.push(TimedCommand {
                        time: t,
                        command: Planned::Command(command),
                        line: seg.line,
                    });
                    t += (target - speed).abs() / rate;
                    speed = target;
                }
                SpeedSegment::Dwell { duration } => t += duration,
            }
            if t > self.duration * (1.0 + 1e-12) {
                return Err(errors.invalid(
                    seg.line,
                    format!(
                        "speed segment {n} ends at {t} s, after the end of the scenario (`duration` = {} s, line {})",
                        self.duration, self.duration_line
                    ),
                ));
            }
        }

        let mut track = DefectTrack {
            params: config.defect,
            growth: None,
        };
        for (i, e) in self.events.iter().enumerate() {
            let n = i + 1;
            let command = match e.action {
                Action::Sfd(s) => {
                    let wanted = s.by_support(&config.supports).map_err(|name| {
                        errors.invalid(e.line, format!("event {n}: no damper `{name}` on this rig"))
                    })?;
                    Planned::Command(Command::Dampers(wanted))
                }
                Action::Defect(d) => {
                    let mut p = track.at(e.at);
                    p.present = d.present;
                    p.depth = d.depth.unwrap_or(p.depth);
                    p.length = d.length.unwrap_or(p.length);
                    p.initial_angle = d.initial_angle.unwrap_or(p.initial_angle);
                    p.location = d.location.unwrap_or(p.location);
                    Command::Defect(p)
                        .check(config)
                        .map_err(|err| errors.invalid(e.line, format!("event {n}: {err}")))?;
                    track = DefectTrack {
                        params: p,
                        growth: None,
                    };
                    Planned::Command(Command::Defect(p))
                }
                Action::DefectGrowth(g) => {
                    let now = track.at(e.at);
                    if !now.present {
                        return Err(errors.invalid(
                            e.line,
                            format!(
                                "event {n}: `defect_growth` at {} s, but no defect is present then",
                                e.at
                            ),
                        ));
                    }
                    let circumference = TAU * now.location.surface_radius(&config.bearing);
                    check_growth(&g, &now, circumference)
                        .map_err(|reason| errors.invalid(e.line, format!("event {n}: {reason}")))?;
                    // The grown defect obeys the rules of its surface.
                    let grown = DefectParams {
                        depth: g.until_depth.unwrap_or(now.depth),
                        length: g.until_length.unwrap_or(now.length),
                        ..now
                    };
                    Command::Defect(grown)
                        .check(config)
                        .map_err(|err| errors.invalid(e.line, format!("event {n}: {err}")))?;
                    track = DefectTrack {
                        params: now,
                        growth: Some((e.at, g)),
                    };
                    Planned::DefectGrowth(g)
                }
            };
            commands.push(TimedCommand {
                time: e.at,
                command,
                line: e.line,
            });
        }
        // Stable: speed commands first among equal times, then events in
        // file order.
        commands.sort_by(|a, b| a.time.total_cmp(&b.time));
        Ok(commands)
    }
}

fn check_growth(g: &DefectGrowth, now: &DefectParams, circumference: f64) -> Result<(), String> {
    for (name, rate) in [("depth_rate", g.depth_rate), ("length_rate", g.length_rate)] {
        if !finite_non_negative(rate) {
            return Err(format!("`{name}` = {rate} m/s must be finite and >= 0"));
        }
    }
    if g.depth_rate == 0.0 && g.length_rate == 0.0 {
        return Err("`defect_growth` needs a positive `depth_rate` or `length_rate`".into());
    }
    if g.depth_rate > 0.0 {
        match g.until_depth {
            Some(u) if u.is_finite() && u > now.depth => {}
            Some(u) => {
                return Err(format!(
                    "`until_depth` = {u} m must be finite and deeper than the depth then ({} m)",
                    now.depth
                ))
            }
            None => return Err("`depth_rate` needs an `until_depth`".into()),
        }
    }
    if g.length_rate > 0.0 {
        match g.until_length {
            Some(u) if u.is_finite() && u > now.length && u < circumference => {}
            Some(u) => {
                return Err(format!(
                    "`until_length` = {u} m must be longer than the length then ({} m) and shorter than the circumference of the surface that carries it, {circumference} m",
                    now.length
                ))
            }
            None => return Err("`length_rate` needs an `until_length`".into()),
        }
    }
    Ok(())
}

/// The defect as the script leaves it, for checking later events.
struct DefectTrack {
    params: DefectParams,
    growth: Option<(f64, DefectGrowth)>,
}

impl DefectTrack {
    fn at(&self, t: f64) -> DefectParams {
        let mut p = self.params;
        if let Some((t0, g)) = self.growth {
            let (depth, length) = grown(&g, p.depth, p.length, t - t0);
            p.depth = depth;
            p.length = length;
        }
        p
    }
}

/// Depth and length `elapsed` seconds into growth `g` from `depth`, `length`.
pub(crate) fn grown(g: &DefectGrowth, depth: f64, length: f64, elapsed: f64) -> (f64, f64) {
    let grow = |v: f64, rate: f64, until: Option<f64>| {
        if rate > 0.0 {
            (v + rate * elapsed.max(0.0)).min(until.unwrap_or(v))
        } else {
            v
        }
    };
    (
        grow(depth, g.depth_rate, g.until_depth),
        grow(length, g.length_rate, g.until_length),
    )
}

/// A raw segment to a checked one.
fn segment(
    s: &RawSegment,
    i: usize,
    line: usize,
    errors: &Errors,
) -> Result<SpeedSegment, ScenarioError> {
    let n = i + 1;
    let fail = |reason: String| Err(errors.invalid(line, format!("speed segment {n}: {reason}")));
    let check_ratio = |r: Option<f64>| match r {
        Some(r) if !finite_positive(r) => Err(errors.invalid(
            line,
            format!("speed segment {n}: `ratio` = {r} must be finite and > 0"),
        )),
        _ => Ok(()),
    };
    let check_time = |name: &str, v: f64| {
        if finite_non_negative(v) {
            Ok(())
        } else {
            Err(errors.invalid(
                line,
                format!("speed segment {n}: `{name}` = {v} s must be finite and >= 0"),
            ))
        }
    };
    match (s.hold, s.ramp, s.dwell) {
        (Some(speed), None, None) => {
            if s.rate.is_some() {
                return fail("`hold` takes `for` (and `ratio`), not `rate`".into());
            }
            let Some(duration) = s.for_s else {
                return fail("`hold` needs `for` (seconds to stay)".into());
            };
            check_time("for", duration)?;
            check_ratio(s.ratio)?;
            if !finite_non_negative(speed) {
                return fail(format!("`hold` = {speed} rad/s must be finite and >= 0"));
            }
            Ok(SpeedSegment::Hold {
                speed,
                duration,
                ratio: s.ratio,
            })
        }
        (None, Some(target), None) => {
            if s.for_s.is_some() {
                return fail(
                    "`ramp` lasts as long as its `rate` makes it; add a `dwell` to stay".into(),
                );
            }
            let Some(rate) = s.rate else {
                return fail("`ramp` needs `rate` (rad/s²)".into());
            };
            if !finite_positive(rate) {
                return fail(format!("`rate` = {rate} rad/s² must be finite and > 0"));
            }
            check_ratio(s.ratio)?;
            if !finite_non_negative(target) {
                return fail(format!("`ramp` = {target} rad/s must be finite and >= 0"));
            }
            Ok(SpeedSegment::Ramp {
                target,
                rate,
                ratio: s.ratio,
            })
        }
        (None, None, Some(duration)) => {
            if s.rate.is_some() || s.for_s.is_some() || s.ratio.is_some() {
                return fail("`dwell` takes only its duration".into());
            }
            check_time("dwell", duration)?;
            Ok(SpeedSegment::Dwell { duration })
        }
        _ => fail("needs exactly one of `hold`, `ramp`, `dwell`".into()),
    }
}
