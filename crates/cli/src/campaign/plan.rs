//! The campaign file (`preset:` or `rig:`, `duration:`, `matrix:`,
//! `degradation:`): its checks, its jobs (the product of the matrix lists)
//! and each job's rig and scenario.

use std::fmt::Write as _;
use std::path::Path;

use rotor_model::config::PRESETS;
use rotor_model::input_file::read_input_file;
use rotor_scenario::{Degradation, Scenario, MAX_DURATION_S};
use rotor_session::RigSetup;
use serde::Deserialize;
use serde_yaml::Value;

use crate::campaign_regimes::{self as regimes, SNAPSHOT_KEY, SPEED_CHANGE_KEY};

/// The most jobs a campaign makes: 100 000. Every job is checked against
/// the rig before the first bag (0.27 ms of CPU each: 30 s for 100 000),
/// and `index.csv` holds a row per job; a larger matrix is far likelier a
/// typo than a plan.
pub const MAX_JOBS: u64 = 100_000;
/// The most matrix keys: 64 (the columns of `index.csv`).
pub const MAX_MATRIX_KEYS: usize = 64;
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCampaign {
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    preset: Option<String>,
    #[serde(default)]
    rig: Option<String>,
    duration: f64,
    #[serde(default)]
    matrix: serde_yaml::Mapping,
    #[serde(default)]
    degradation: Option<Degradation>,
}

/// A parsed campaign: the rig, the duration and the matrix.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// A preset name or a rig file's path (resolved against the campaign file).
    rig: String,
    /// Seconds of simulated time per job.
    pub(super) duration: f64,
    /// The matrix keys in file order, each with its values (YAML scalars as text).
    matrix: Vec<(String, Vec<String>)>,
    /// The number of jobs (checked against [`MAX_JOBS`]).
    len: u64,
    /// What makes the bags: rig (with its file's text), duration, matrix.
    pub(super) identity: String,
    /// A run to failure whose snapshots are the jobs (matrix key
    /// `snapshot`, first).
    pub(super) degradation: Option<Degradation>,
}

/// One job: its index and the value of each matrix key.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// 0-based.
    pub index: u64,
    /// (key, value) in matrix order.
    pub values: Vec<(String, String)>,
}

impl Job {
    /// The bag folder, relative to the campaign's output folder.
    pub fn bag(&self) -> String {
        format!("job_{:04}", self.index)
    }
}

/// A scalar of the matrix as text (as `--set` takes it).
fn scalar(key: &str, v: &Value) -> Result<String, String> {
    match v {
        Value::Bool(b) => Ok(b.to_string()),
        Value::Number(n) => Ok(n.to_string()),
        Value::String(s) => Ok(s.clone()),
        _ => Err(format!(
            "matrix.{key}: each value must be a single scalar (number, bool or name)"
        )),
    }
}

/// The matrix key that names a fault case: `inner`, `outer`, `roller` (the
/// first defect present there) or [`NO_FAULT`] (no defect), so that one list
/// can hold the healthy rig beside the faulty ones.
const FAULT_KEY: &str = "fault";
/// The `fault` value of a healthy job.
const NO_FAULT: &str = "none";

/// The configuration keys a matrix key sets (`speed` is the LP speed the
/// rig starts at and holds; `fault` sets the defect's presence and location).
fn config_keys(key: &str) -> Vec<&str> {
    match key {
        "speed" => vec!["drive.initial_lp_speed"],
        FAULT_KEY => vec!["defect.present", "defect.location"],
        _ => vec![key],
    }
}

/// The configuration overrides of one matrix value.
fn matrix_overrides(key: &str, value: &str) -> Vec<(String, String)> {
    match (key, value) {
        (FAULT_KEY, NO_FAULT) => vec![("defect.present".into(), "false".into())],
        (FAULT_KEY, location) => vec![
            ("defect.present".into(), "true".into()),
            ("defect.location".into(), location.into()),
        ],
        _ => config_keys(key)
            .into_iter()
            .map(|k| (k.to_string(), value.to_string()))
            .collect(),
    }
}

/// Two matrix keys that set the same value, or one inside the other
/// (`defect` and `defect.depth`), are refused with both names: the last
/// would silently win and the index would label the bag with the other.
fn check_distinct(keys: &[&str]) -> Result<(), String> {
    for (i, a) in keys.iter().enumerate() {
        for b in &keys[..i] {
            for ca in config_keys(a) {
                for cb in config_keys(b) {
                    let nested =
                        ca.starts_with(&format!("{cb}.")) || cb.starts_with(&format!("{ca}."));
                    if ca == cb || nested {
                        let how = if ca == cb {
                            format!("both set `{ca}`")
                        } else {
                            "one lies inside the other".to_string()
                        };
                        return Err(format!(
                            "matrix keys `{b}` and `{a}` set the same value ({how}): keep one"
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The number of jobs of lists of these lengths, or why it is too many.
fn job_count(lengths: &[(String, usize)]) -> Result<u64, String> {
    let mut n: u64 = 1;
    for (_, len) in lengths {
        n = n
            .checked_mul(*len as u64)
            .filter(|&n| n <= MAX_JOBS)
            .ok_or_else(|| {
                let product: Vec<String> = lengths.iter().map(|(_, l)| l.to_string()).collect();
                format!(
                    "the matrix makes {} jobs, over the limit of {MAX_JOBS} (MAX_JOBS)",
                    product.join(" x ")
                )
            })?;
    }
    Ok(n)
}

/// The value `key` has in the set-up a job ran (`None` if it is not a
/// single value there).
fn plant_value(tree: &Value, key: &str) -> Option<String> {
    if key == FAULT_KEY {
        return match plant_value(tree, "defect.present")?.as_str() {
            "false" => Some(NO_FAULT.to_string()),
            _ => plant_value(tree, "defect.location"),
        };
    }
    let mut v = tree;
    for part in config_keys(key).first()?.split('.') {
        v = v.as_mapping()?.get(part)?;
    }
    match v {
        Value::Bool(b) => Some(b.to_string()),
        Value::Number(n) => Some(n.to_string()),
        Value::String(s) => Some(s.clone()),
        _ => None,
    }
}

impl Campaign {
    /// Read and check a campaign file (the jobs' rigs are checked by
    /// [`Self::rows`]).
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let file = path.display().to_string();
        let text = read_input_file(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
        let mut raw: RawCampaign =
            serde_yaml::from_str(&text).map_err(|e| format!("{file}: {e}"))?;
        let _ = raw.description;
        let rig = match (raw.preset.take(), raw.rig.take()) {
            (Some(p), None) => p,
            (None, Some(r)) => {
                let p = Path::new(&r);
                if p.is_relative() {
                    path.parent()
                        .unwrap_or(Path::new("."))
                        .join(p)
                        .display()
                        .to_string()
                } else {
                    r
                }
            }
            (None, None) => "defect".to_string(),
            (Some(_), Some(_)) => {
                return Err(format!("{file}: name either `preset:` or `rig:`, not both"))
            }
        };
        if !(raw.duration.is_finite() && raw.duration > 0.0) {
            return Err(format!(
                "{file}: duration = {} s must be finite and > 0",
                raw.duration
            ));
        }
        if raw.duration > MAX_DURATION_S {
            return Err(format!(
                "{file}: duration = {} s is over the limit of {MAX_DURATION_S} s (MAX_DURATION_S)",
                raw.duration
            ));
        }
        if let Some(life) = &raw.degradation {
            life.check()
                .map_err(|e| format!("{file}: degradation: {e}"))?;
            // The snapshots set the defect: a matrix key that sets it too
            // would silently win over them.
            for k in raw.matrix.keys().filter_map(Value::as_str) {
                if k == SNAPSHOT_KEY || k == "defect" || k.starts_with("defect.") {
                    return Err(format!(
                        "{file}: `matrix.{k}` and `degradation:` both set the defect: keep one"
                    ));
                }
            }
            // The snapshots first: they vary slowest.
            let mut matrix = serde_yaml::Mapping::new();
            matrix.insert(
                SNAPSHOT_KEY.into(),
                (0..life.snapshots)
                    .map(|i| Value::from(u64::from(i)))
                    .collect(),
            );
            matrix.extend(std::mem::take(&mut raw.matrix));
            raw.matrix = matrix;
        }
        if raw.matrix.is_empty() {
            return Err(format!("{file}: `matrix:` names no key"));
        }
        if raw.matrix.len() > MAX_MATRIX_KEYS {
            return Err(format!(
                "{file}: `matrix:` names {} keys, over the limit of {MAX_MATRIX_KEYS} (MAX_MATRIX_KEYS)",
                raw.matrix.len()
            ));
        }
        let mut keys = Vec::new();
        for k in raw.matrix.keys() {
            keys.push(
                k.as_str()
                    .ok_or_else(|| format!("{file}: matrix keys are dotted names"))?,
            );
        }
        check_distinct(&keys).map_err(|e| format!("{file}: {e}"))?;
        let mut lengths = Vec::new();
        for (key, v) in keys.iter().zip(raw.matrix.values()) {
            let n = v.as_sequence().map_or(0, Vec::len);
            if n == 0 {
                return Err(format!("{file}: matrix.{key} must be a non-empty list"));
            }
            lengths.push((key.to_string(), n));
        }
        let len = job_count(&lengths).map_err(|e| format!("{file}: {e}"))?;
        let mut matrix = Vec::new();
        for (key, v) in keys.iter().zip(raw.matrix.values()) {
            let values = v
                .as_sequence()
                .into_iter()
                .flatten()
                .map(|x| scalar(key, x))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| format!("{file}: {e}"))?;
            matrix.push((key.to_string(), values));
        }
        // A rig file's text is part of what the bags are made of.
        let rig_text = if PRESETS.contains(&rig.as_str()) {
            String::new()
        } else {
            read_input_file(Path::new(&rig))
                .map_err(|e| format!("{file}: rig {rig}: cannot read: {e}"))?
        };
        // A campaign without a degradation keeps its identity (and its
        // folders' marker) as before.
        let life = raw
            .degradation
            .map_or(String::new(), |d| format!("degradation {d:?}\n"));
        let identity = format!(
            "rig {rig}\n{rig_text}\nduration {:?}\nmatrix {matrix:?}\n{life}",
            raw.duration
        );
        Ok(Self {
            rig,
            duration: raw.duration,
            matrix,
            len,
            identity,
            degradation: raw.degradation,
        })
    }

    /// Number of jobs: the product of the lists' lengths.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Job `index` (the last key varies fastest).
    /// Every job, in index order.
    pub fn jobs(&self) -> impl Iterator<Item = Job> + '_ {
        (0..self.len()).filter_map(|i| self.job(i))
    }

    pub fn job(&self, index: u64) -> Option<Job> {
        (index < self.len()).then(|| {
            let mut rest = index;
            let mut values = vec![(String::new(), String::new()); self.matrix.len()];
            for (i, (key, list)) in self.matrix.iter().enumerate().rev() {
                let n = list.len() as u64;
                // `rest % n` < n = list.len(): a valid index.
                values[i] = (key.clone(), list[(rest % n) as usize].clone());
                rest /= n;
            }
            Job { index, values }
        })
    }

    /// The whole rig file of a job: `speed` sets the LP speed the rig starts
    /// at and holds (`drive.initial_lp_speed`); every other key overrides.
    /// A run to failure's snapshot sets the defect as it stands then;
    /// `speed_change` is the job's scenario's.
    pub(super) fn setup(&self, job: &Job) -> Result<RigSetup, String> {
        let mut overrides: Vec<(String, String)> = Vec::new();
        for (k, v) in &job.values {
            match k.as_str() {
                SPEED_CHANGE_KEY => drop(regimes::speed_change(v)?),
                SNAPSHOT_KEY => {
                    if let Some(life) = &self.degradation {
                        let i = regimes::snapshot(life, v)?;
                        overrides.extend(regimes::snapshot_overrides(life, i));
                    }
                }
                _ => overrides.extend(matrix_overrides(k, v)),
            }
        }
        RigSetup::load(&self.rig, &overrides).map_err(|e| e.to_string())
    }

    /// The job's scenario: hold the start speed for the duration, or with
    /// a `speed_change` ramp through it over the duration; a run to
    /// failure's snapshot sets the surfaces' roughness then.
    pub(super) fn scenario(&self, job: &Job, setup: &RigSetup) -> Result<Scenario, String> {
        let value = |key: &str| job.values.iter().find(|(k, _)| k == key).map(|(_, v)| v);
        let change = value(SPEED_CHANGE_KEY)
            .map(|v| regimes::speed_change(v))
            .transpose()?;
        let roughness = match (&self.degradation, value(SNAPSHOT_KEY)) {
            (Some(life), Some(v)) => Some(regimes::snapshot_roughness(
                life,
                regimes::snapshot(life, v)?,
            )),
            _ => None,
        };
        let text = regimes::job_scenario(
            job.index,
            self.duration,
            setup.rig.drive.initial_lp_speed,
            change,
            roughness,
        );
        let scenario = Scenario::from_yaml_str(&text, &format!("campaign job {}", job.index))
            .map_err(|e| e.to_string())?;
        // A ramp the rig cannot run is refused before any bag.
        scenario.check(&setup.rig).map_err(|e| e.to_string())?;
        Ok(scenario)
    }

    /// The first line of `index.csv`.
    pub fn index_header(&self) -> String {
        let mut out = String::from("job,bag");
        for (key, _) in &self.matrix {
            out.push(',');
            out.push_str(key);
        }
        out
    }

    /// Each job checked against its rig, in order, with its row of
    /// `index.csv` (the values as the job's set-up holds them); the first
    /// refusal ends it.
    pub fn rows(&self) -> impl Iterator<Item = Result<String, String>> + '_ {
        (0..self.len).map(move |i| {
            let job = self
                .job(i)
                .ok_or_else(|| format!("job {i}: out of range"))?;
            let setup = self.setup(&job).map_err(|e| format!("job {i}: {e}"))?;
            self.scenario(&job, &setup)
                .map_err(|e| format!("job {i}: {e}"))?;
            let mut row = format!("{},{}", job.index, job.bag());
            for (_, value) in plant_values(&job, &setup) {
                let _ = write!(row, ",{value}");
            }
            Ok(row)
        })
    }
}

/// The job's matrix values as its set-up holds them (the text of the
/// matrix where the set-up has no single value under the key).
pub(super) fn plant_values(job: &Job, setup: &RigSetup) -> Vec<(String, String)> {
    let tree = setup.to_value();
    job.values
        .iter()
        .map(|(k, v)| {
            (
                k.clone(),
                plant_value(&tree, k).unwrap_or_else(|| v.clone()),
            )
        })
        .collect()
}
