//! Parsing: YAML text to a [`Scenario`] whose every item is well formed
//! (finite, in order, within the stated limits), each refusal naming its
//! line.

use crate::format::{
    Action, Event, Scenario, Segment, SpeedSegment, BUILTIN_SCENARIOS, MAX_DURATION_S,
    MAX_SCRIPT_ITEMS,
};
use crate::locate::{line_of, Seg};
use crate::{DefectChange, DefectGrowth, Degradation, ScenarioError, SfdSwitch};
use serde::Deserialize;
use std::path::{Path, PathBuf};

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
    degradation: Option<Degradation>,
    roughness: Option<f64>,
}

/// Builds errors for one source text.
pub(crate) struct Errors<'a> {
    pub(crate) file: &'a str,
}

impl Errors<'_> {
    pub(crate) fn invalid(&self, line: usize, reason: String) -> ScenarioError {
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

pub(crate) fn finite_non_negative(v: f64) -> bool {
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
        let text = rotor_model::input_file::read_input_file(path).map_err(|source| {
            ScenarioError::Read {
                file: file.clone(),
                source,
            }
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
        if raw.duration > MAX_DURATION_S {
            return Err(errors.invalid(
                duration_line,
                format!(
                    "`duration` = {} s is over the limit of {MAX_DURATION_S} s (MAX_DURATION_S)",
                    raw.duration
                ),
            ));
        }
        for (list, n) in [("speed", raw.speed.len()), ("events", raw.events.len())] {
            if n > MAX_SCRIPT_ITEMS {
                return Err(errors.invalid(
                    line(&[Seg::Key(list)]),
                    format!(
                        "`{list}` holds {n} items, over the limit of {MAX_SCRIPT_ITEMS} (MAX_SCRIPT_ITEMS)"
                    ),
                ));
            }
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
                e.degradation.map(Action::Degradation),
                e.roughness.map(Action::Roughness),
            ];
            let mut given = actions.iter().flatten();
            let (Some(&action), None) = (given.next(), given.next()) else {
                return Err(errors.invalid(
                    at_line,
                    format!("event {n}: needs exactly one of `sfd`, `defect`, `defect_growth`, `degradation`, `roughness`"),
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
