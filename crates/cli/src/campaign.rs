//! `rotor-rig campaign FILE.yaml --out DIR [--jobs N] [--index I] [--list] [--redo]`:
//! a labelled dataset as a matrix of runs, each recorded like `record`
//! into a rosbag2 MCAP bag.
//!
//! ```yaml
//! preset: defect            # or `rig: FILE.yaml` (relative to this file)
//! duration: 1.0             # s of simulated time per job
//! matrix:                   # configuration keys in dotted form, `speed` or `fault`
//!   speed: [600.0, 700.0]   # the LP speed held, rad/s (the rig starts there)
//!   defect.present: [true, false]
//! ```
//!
//! `fault: [inner, outer, roller, none]` names fault cases: the defect
//! present at that location, or (`none`) the healthy rig.
//!
//! The jobs are the product of the lists in the order written (the last key
//! varies fastest), numbered from 0. Job I writes the bag folder
//! `DIR/job_I` (I with 4 digits) holding the bag, its `metadata.yaml`,
//! `labels.yaml` (the job's matrix values as the plant ran them and the
//! ground truth of its fault) and its manifest; `DIR/index.csv` lists
//! every job (`job`, `bag`, one column per matrix key named as the key) and
//! `DIR/rotor-rig-campaign.json` marks the folder as this campaign's.
//!
//! A job is written under a temporary name and renamed into place when
//! complete ([`crate::output_folder`]): a rerun skips complete jobs (or,
//! with `--redo`, replaces them, checked against their manifests), removes
//! the partial folders of killed runs, and refuses to touch anything it did
//! not write. SIGINT or SIGTERM closes the running jobs' bags properly and
//! stops. A bag is a function of the campaign file and the job index alone
//! (simulated-time stamps, seeded noise, no wall clock, no host name), so
//! `--index I` on any machine gives the bytes of job I of the full run:
//! that is how Slurm job arrays, Kubernetes Indexed Jobs or GNU parallel
//! spread a campaign (docs/CAMPAIGNS.md).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ros2_glue::ros_args::checked_namespace;
use rotor_model::config::PRESETS;
use rotor_model::frequencies::CharacteristicFrequencies;
use rotor_model::input_file::read_input_file;
use rotor_scenario::{Degradation, GroundTruth, Scenario, MAX_DURATION_S};
use rotor_session::RigSetup;
use serde::{Deserialize, Serialize};
use serde_yaml::Value;

use crate::campaign_regimes::{self as regimes, SNAPSHOT_KEY, SPEED_CHANGE_KEY};
use crate::output_folder::{self, Final, Partial};
use crate::record::{record_bag, RecordError};

/// The most jobs a campaign makes: 100 000. Every job is checked against
/// the rig before the first bag (0.27 ms of CPU each: 30 s for 100 000),
/// and `index.csv` holds a row per job; a larger matrix is far likelier a
/// typo than a plan.
pub const MAX_JOBS: u64 = 100_000;
/// The most matrix keys: 64 (the columns of `index.csv`).
pub const MAX_MATRIX_KEYS: usize = 64;
/// The most jobs run at once by one process: 256 (each is a thread with
/// its own simulation; the machine's cores are the real limit).
pub const MAX_PARALLEL_JOBS: usize = 256;
/// The campaign's marker in its output folder.
const CAMPAIGN_MARKER: &str = "rotor-rig-campaign.json";

/// Arguments of `campaign`.
#[derive(Args)]
pub struct CampaignArgs {
    /// The campaign file (YAML: `preset:` or `rig:`, `duration:`, `matrix:`).
    pub file: PathBuf,
    /// Output folder (created if missing; if it exists it must be this
    /// campaign's, or empty).
    #[arg(long)]
    pub out: PathBuf,
    /// Jobs run at once (1 to 256).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Run exactly job I (0-based), e.g. `$SLURM_ARRAY_TASK_ID`.
    #[arg(long)]
    pub index: Option<u64>,
    /// Print the jobs (index.csv), each as it is checked, and run nothing.
    #[arg(long)]
    pub list: bool,
    /// Rerun complete jobs too (each replaced only after its files match
    /// its manifest); without it a rerun skips them.
    #[arg(long)]
    pub redo: bool,
    /// Namespace of the topics (the node's, default /rig).
    #[arg(long, default_value = "/rig")]
    pub ns: String,
}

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
    duration: f64,
    /// The matrix keys in file order, each with its values (YAML scalars as text).
    matrix: Vec<(String, Vec<String>)>,
    /// The number of jobs (checked against [`MAX_JOBS`]).
    len: u64,
    /// What makes the bags: rig (with its file's text), duration, matrix.
    identity: String,
    /// A run to failure whose snapshots are the jobs (matrix key
    /// `snapshot`, first).
    degradation: Option<Degradation>,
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
    fn setup(&self, job: &Job) -> Result<RigSetup, String> {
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
    fn scenario(&self, job: &Job, setup: &RigSetup) -> Result<Scenario, String> {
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
fn plant_values(job: &Job, setup: &RigSetup) -> Vec<(String, String)> {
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

/// `labels.yaml` of a job: its matrix values as the plant ran them, its
/// fault's ground truth at the held speeds (the bag's `state` topic
/// carries it per message), the mean slip and the lines where it puts them
/// as the truth at the job's end has them (they depend on the load the run
/// found), and a run to failure's `life` lines.
fn labels_yaml(
    job: &Job,
    setup: &RigSetup,
    duration: f64,
    end: &GroundTruth,
    life: Option<String>,
) -> String {
    let rig = &setup.rig;
    let lp = rig.drive.initial_lp_speed;
    let f = CharacteristicFrequencies::new(
        lp,
        rig.drive.speed_ratio * lp,
        rig.bearing.rollers,
        rig.bearing.inner_radius,
        rig.bearing.outer_radius,
    );
    let mut out = format!("job: {}\nduration_s: {duration:?}\nmatrix:\n", job.index);
    for (k, v) in plant_values(job, setup) {
        let _ = writeln!(out, "  {k}: {v}");
    }
    let d = &rig.defect;
    let _ = write!(
        out,
        "truth:\n  lp_speed_rad_s: {lp:?}\n  hp_speed_rad_s: {:?}\n  bearing_slip: {:?}\n  faults:\n",
        rig.drive.speed_ratio * lp,
        rig.bearing.slip
    );
    let faults: Vec<_> = std::iter::once(d)
        .chain(&rig.defects)
        .filter(|d| d.present)
        .collect();
    if faults.is_empty() {
        out.push_str("    []\n");
    }
    for d in faults {
        let _ = writeln!(
            out,
            "    - {{ location: {}, depth_m: {:?}, length_m: {:?}, initial_angle_rad: {:?}, onset_s: 0.0, line_hz: {:?} }}",
            d.location.name(),
            d.depth,
            d.length,
            d.initial_angle,
            f.defect_lines(d.location, d.waviness).first_or_zero()
        );
    }
    let _ = writeln!(
        out,
        "  lines_hz: {{ lp: {:?}, hp: {:?}, cage: {:?}, inner: {:?}, outer: {:?}, roller_spin: {:?}, roller: {:?} }}",
        f.lp_hz, f.hp_hz, f.cage_hz, f.inner_defect_hz, f.outer_defect_hz, f.roller_spin_hz, f.roller_defect_hz
    );
    let s = &end.slipping_frequencies;
    let _ = writeln!(
        out,
        "  at_end: {{ time_s: {:?}, lp_speed_rad_s: {:?}, mean_slip: {:?}, slipping_lines_hz: {{ cage: {:?}, inner: {:?}, outer: {:?}, roller: {:?} }} }}",
        end.time, end.lp_speed, end.mean_slip, s.cage_hz, s.inner_defect_hz, s.outer_defect_hz, s.roller_defect_hz
    );
    out.push_str(&life.unwrap_or_default());
    out
}

/// The campaign's marker: which campaign a folder holds.
#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct CampaignMarker {
    /// CRC-32 of the campaign's identity (rig, duration, matrix, namespace).
    campaign: String,
    /// The campaign file it was first run from, for messages.
    file: String,
    /// Its number of jobs.
    jobs: u64,
}

/// Claim `out` for campaign `marker`: a new or empty folder gets the
/// marker; a folder with the same marker is this campaign's; anything else
/// (another campaign, or an `index.csv` without a marker) is refused.
fn claim_folder(out: &Path, marker: &CampaignMarker) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("--out {}: {e}", out.display()))?;
    let path = out.join(CAMPAIGN_MARKER);
    let read = |path: &Path| -> Result<CampaignMarker, String> {
        let text = read_input_file(path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    };
    if !path.exists() {
        let index = out.join("index.csv");
        if index.exists() {
            return Err(format!(
                "--out {}: holds an index.csv but no {CAMPAIGN_MARKER}: not a folder this tool wrote; it is left as it is (choose another --out)",
                out.display()
            ));
        }
        // Created once, atomically: a hard link fails if another process
        // made it first (then its marker is read below).
        let tmp = out.join(format!(".{CAMPAIGN_MARKER}.{}", std::process::id()));
        let text = serde_json::to_string_pretty(marker).map_err(|e| e.to_string())?;
        std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let linked = std::fs::hard_link(&tmp, &path);
        let _ = std::fs::remove_file(&tmp);
        if let Err(e) = linked {
            if e.kind() != std::io::ErrorKind::AlreadyExists {
                return Err(format!("{}: {e}", path.display()));
            }
        }
    }
    let found = read(&path)?;
    if found.campaign != marker.campaign {
        return Err(format!(
            "--out {}: holds campaign {} (first run from {}, {} jobs), not this one ({}): it is left as it is (choose another --out)",
            out.display(),
            found.campaign,
            found.file,
            found.jobs,
            marker.campaign
        ));
    }
    Ok(())
}

/// Write `text` to `path` through a temporary file and a rename, so that
/// several processes writing the same index never leave a torn file.
fn write_atomically(path: &Path, text: &str) -> Result<(), String> {
    let tmp = path.with_extension(format!("csv.tmp{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// What became of a job.
enum Outcome {
    /// Its bag folder is in place.
    Written,
    /// It was complete already.
    Skipped,
    /// A signal stopped it; its closed bag stays in its partial folder.
    Interrupted(String),
}

/// How the jobs of one invocation run.
struct RunOptions<'a> {
    /// `--redo`.
    redo: bool,
    /// The jobs with partial folders when the run started.
    with_partials: &'a std::collections::BTreeSet<String>,
}

/// Run one job into `out`.
fn run_job(
    campaign: &Campaign,
    id: &str,
    job: &Job,
    out: &Path,
    ns: &str,
    run: &RunOptions<'_>,
) -> Result<Outcome, RecordError> {
    let failed = |e: String| RecordError::Failed(format!("job {}: {e}", job.index));
    let target = out.join(job.bag());
    let purpose = format!("rotor-rig campaign {id} job {}", job.index);
    if run.with_partials.contains(&job.bag()) {
        for note in output_folder::clean_stale(&target, &purpose).map_err(failed)? {
            errln!("rotor-rig: job {}: {note}", job.index);
        }
    }
    let redo = run.redo;
    match output_folder::final_state(&target, &purpose).map_err(failed)? {
        Final::Complete(_) if !redo => return Ok(Outcome::Skipped),
        Final::Complete(_) => output_folder::remove_complete(&target, &purpose).map_err(failed)?,
        Final::Absent => {}
    }
    let setup = campaign.setup(job).map_err(failed)?;
    let scenario = campaign.scenario(job, &setup).map_err(failed)?;
    let partial = Partial::begin(&target, &purpose).map_err(failed)?;
    let recorded = match record_bag(&setup, &scenario, &partial.dir, &job.bag(), ns, |_| {}) {
        Ok(r) => r,
        Err(e) => {
            let _ = partial.discard();
            return Err(match e {
                RecordError::NoSpace(m) => RecordError::NoSpace(format!("job {}: {m}", job.index)),
                RecordError::Failed(m) => failed(m),
            });
        }
    };
    if let Some(t) = recorded.interrupted_at_s {
        return Ok(Outcome::Interrupted(format!(
            "job {}: interrupted at {t:.3} s of {} s: its bag is closed (summary and metadata.yaml) in {}; a rerun redoes the job",
            job.index,
            campaign.duration,
            partial.dir.display()
        )));
    }
    let labels = partial.dir.join("labels.yaml");
    let life = campaign.degradation.as_ref().and_then(|life| {
        let (_, v) = job.values.iter().find(|(k, _)| k == SNAPSHOT_KEY)?;
        Some(regimes::life_labels(life, regimes::snapshot(life, v).ok()?))
    });
    let text = labels_yaml(job, &setup, campaign.duration, &recorded.truth, life);
    std::fs::write(&labels, text).map_err(|e| {
        if e.kind() == std::io::ErrorKind::StorageFull {
            RecordError::NoSpace(format!(
                "{}: no space left on the device (ENOSPC)",
                labels.display()
            ))
        } else {
            failed(format!("{}: {e}", labels.display()))
        }
    })?;
    // `false`: a concurrent run of the same job finished first; its bag
    // has the same bytes.
    partial.commit().map_err(failed)?;
    Ok(Outcome::Written)
}

/// Run `campaign`.
pub fn campaign(args: &CampaignArgs) -> Result<(), String> {
    let campaign = Campaign::from_file(&args.file)?;
    let ns = checked_namespace(&args.ns).map_err(|e| format!("--ns: {e}"))?;
    let file = args.file.display().to_string();
    if args.list {
        outln!("{}", campaign.index_header())?;
        for row in campaign.rows() {
            outln!("{}", row.map_err(|e| format!("{file}: {e}"))?)?;
        }
        return Ok(());
    }
    if !(1..=MAX_PARALLEL_JOBS).contains(&args.jobs) {
        return Err(format!(
            "--jobs {}: must be 1 to {MAX_PARALLEL_JOBS} (MAX_PARALLEL_JOBS)",
            args.jobs
        ));
    }
    if let Some(i) = args.index {
        if i >= campaign.len() {
            return Err(format!(
                "--index {i}: the campaign has jobs 0 to {}",
                campaign.len().saturating_sub(1)
            ));
        }
    }
    // Every job is checked before the first bag is written.
    let mut index = campaign.index_header();
    index.push('\n');
    for row in campaign.rows() {
        index.push_str(&row.map_err(|e| format!("{file}: {e}"))?);
        index.push('\n');
    }
    let id = format!(
        "{:08x}",
        crc32fast::hash(format!("{}ns {ns}\n", campaign.identity).as_bytes())
    );
    claim_folder(
        &args.out,
        &CampaignMarker {
            campaign: id.clone(),
            file: file.clone(),
            jobs: campaign.len(),
        },
    )?;
    write_atomically(&args.out.join("index.csv"), &index)?;

    let selected: Vec<u64> = match args.index {
        Some(i) => vec![i],
        None => (0..campaign.len()).collect(),
    };
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::with_draw_target(Some(selected.len() as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("campaign [{bar:40}] {pos}/{len} jobs {msg} eta {eta}")
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
    );
    let with_partials = output_folder::names_with_partials(&args.out)?;
    let options = RunOptions {
        redo: args.redo,
        with_partials: &with_partials,
    };
    crate::interrupt::stop_flag();
    let started = Instant::now();
    let next = AtomicUsize::new(0);
    let disk_full = AtomicBool::new(false);
    let (written, skipped) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let errors = Mutex::new(Vec::new());
    let push = |e: String| errors.lock().unwrap_or_else(|p| p.into_inner()).push(e);
    std::thread::scope(|scope| {
        for _ in 0..args.jobs.min(selected.len()) {
            scope.spawn(|| loop {
                if crate::interrupt::stop_requested() || disk_full.load(Ordering::Relaxed) {
                    break;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = selected.get(i).and_then(|&i| campaign.job(i)) else {
                    break;
                };
                match run_job(&campaign, &id, &job, &args.out, &ns, &options) {
                    Ok(Outcome::Written) => drop(written.fetch_add(1, Ordering::Relaxed)),
                    Ok(Outcome::Skipped) => drop(skipped.fetch_add(1, Ordering::Relaxed)),
                    Ok(Outcome::Interrupted(note)) => push(note),
                    Err(RecordError::NoSpace(e)) => {
                        disk_full.store(true, Ordering::Relaxed);
                        push(format!("{e}; the campaign stops (a rerun resumes it)"));
                    }
                    Err(RecordError::Failed(e)) => push(e),
                }
                bar.inc(1);
                let minutes = started.elapsed().as_secs_f64() / 60.0;
                bar.set_message(format!(
                    "{:.1} jobs/min",
                    bar.position() as f64 / minutes.max(1e-9)
                ));
            });
        }
    });
    bar.finish_and_clear();
    let errors = errors.into_inner().unwrap_or_else(|p| p.into_inner());
    let (written, skipped) = (written.into_inner(), skipped.into_inner());
    let wall = started.elapsed().as_secs_f64();
    outln!(
        "campaign: {written} job(s) written, {skipped} complete already, {} not done, into {} in {wall:.2} s ({:.1} jobs/min, {} at once)",
        selected.len() - written - skipped,
        args.out.display(),
        written as f64 / (wall / 60.0).max(1e-9),
        args.jobs
    )?;
    if crate::interrupt::stop_requested() {
        let mut e = errors;
        e.push("campaign: stopped by a signal; a rerun resumes it".to_string());
        return Err(e.join("\n"));
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("\n"))
    }
}
