//! `rotor-rig campaign FILE.yaml --out DIR [--jobs N] [--index I] [--list]`:
//! a labelled dataset as a matrix of runs, each recorded like `record`
//! into a rosbag2 MCAP bag.
//!
//! ```yaml
//! preset: defect            # or `rig: FILE.yaml` (relative to this file)
//! duration: 1.0             # s of simulated time per job
//! matrix:                   # configuration keys in dotted form, or `speed`
//!   speed: [600.0, 700.0]   # the LP speed held, rad/s (the rig starts there)
//!   defect.present: [true, false]
//! ```
//!
//! The jobs are the product of the lists in the order written (the last key
//! varies fastest), numbered from 0. Job I writes the bag folder
//! `DIR/job_I` (I with 4 digits; a rerun replaces it) holding the bag, its `metadata.yaml` and
//! `labels.yaml` (the job's matrix values and the ground truth of its
//! fault); every run writes `DIR/index.csv` (`job`, `bag`, one column per
//! matrix key named as the key). A bag is a function of the campaign file
//! and the job index alone (simulated-time stamps, seeded noise, no wall
//! clock, no host name), so `--index I` on any machine gives the bytes of
//! job I of the full run: that is how Slurm job arrays, Kubernetes Indexed
//! Jobs or GNU parallel spread a campaign (docs/CAMPAIGNS.md).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rotor_model::frequencies::CharacteristicFrequencies;
use rotor_scenario::Scenario;
use rotor_session::RigSetup;
use serde::Deserialize;
use serde_yaml::Value;

use crate::record::record_bag;

/// Arguments of `campaign`.
#[derive(Args)]
pub struct CampaignArgs {
    /// The campaign file (YAML: `preset:` or `rig:`, `duration:`, `matrix:`).
    pub file: PathBuf,
    /// Output folder (created if missing; a job's bag folder must not exist).
    #[arg(long)]
    pub out: PathBuf,
    /// Jobs run at once.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Run exactly job I (0-based), e.g. `$SLURM_ARRAY_TASK_ID`.
    #[arg(long)]
    pub index: Option<usize>,
    /// Print the jobs (index.csv) and run nothing.
    #[arg(long)]
    pub list: bool,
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
    matrix: serde_yaml::Mapping,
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
}

/// One job: its index and the value of each matrix key.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// 0-based.
    pub index: usize,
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

impl Campaign {
    /// Read and check a campaign file.
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let file = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read: {e}"))?;
        let raw: RawCampaign = serde_yaml::from_str(&text).map_err(|e| format!("{file}: {e}"))?;
        let _ = raw.description;
        let rig = match (raw.preset, raw.rig) {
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
        if raw.matrix.is_empty() {
            return Err(format!("{file}: `matrix:` names no key"));
        }
        let mut matrix = Vec::new();
        for (k, v) in &raw.matrix {
            let key = k
                .as_str()
                .ok_or_else(|| format!("{file}: matrix keys are dotted names"))?
                .to_string();
            let list = v
                .as_sequence()
                .filter(|l| !l.is_empty())
                .ok_or_else(|| format!("{file}: matrix.{key} must be a non-empty list"))?;
            let values = list
                .iter()
                .map(|x| scalar(&key, x))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| format!("{file}: {e}"))?;
            matrix.push((key, values));
        }
        let campaign = Self {
            rig,
            duration: raw.duration,
            matrix,
        };
        // Every job's rig is checked before anything runs.
        for job in campaign.jobs() {
            campaign
                .setup(&job)
                .map_err(|e| format!("{file}: job {}: {e}", job.index))?;
        }
        Ok(campaign)
    }

    /// Number of jobs: the product of the lists' lengths.
    pub fn len(&self) -> usize {
        self.matrix.iter().map(|(_, v)| v.len()).product()
    }

    /// Job `index` (the last key varies fastest).
    pub fn job(&self, index: usize) -> Option<Job> {
        (index < self.len()).then(|| {
            let mut rest = index;
            let mut values = vec![(String::new(), String::new()); self.matrix.len()];
            for (i, (key, list)) in self.matrix.iter().enumerate().rev() {
                values[i] = (key.clone(), list[rest % list.len()].clone());
                rest /= list.len();
            }
            Job { index, values }
        })
    }

    /// Every job, in order.
    pub fn jobs(&self) -> impl Iterator<Item = Job> + '_ {
        (0..self.len()).filter_map(|i| self.job(i))
    }

    /// The whole rig file of a job: `speed` sets the LP speed the rig starts
    /// at and holds (`drive.initial_lp_speed`); every other key overrides.
    fn setup(&self, job: &Job) -> Result<RigSetup, String> {
        let overrides: Vec<(String, String)> = job
            .values
            .iter()
            .map(|(k, v)| {
                let key = if k == "speed" {
                    "drive.initial_lp_speed"
                } else {
                    k
                };
                (key.to_string(), v.clone())
            })
            .collect();
        RigSetup::load(&self.rig, &overrides).map_err(|e| e.to_string())
    }

    /// The job's scenario: hold the start speed for the duration.
    fn scenario(&self, job: &Job) -> Result<Scenario, String> {
        let text = format!(
            "description: campaign job {}\nduration: {:?}\n",
            job.index, self.duration
        );
        Scenario::from_yaml_str(&text, &format!("campaign job {}", job.index))
            .map_err(|e| e.to_string())
    }

    /// `index.csv`: `job,bag,KEY…`, one row per job.
    pub fn index_csv(&self) -> String {
        let mut out = String::from("job,bag");
        for (key, _) in &self.matrix {
            out.push(',');
            out.push_str(key);
        }
        out.push('\n');
        for job in self.jobs() {
            let _ = write!(out, "{},{}", job.index, job.bag());
            for (_, v) in &job.values {
                out.push(',');
                out.push_str(v);
            }
            out.push('\n');
        }
        out
    }
}

/// `labels.yaml` of a job: its matrix values and its fault's ground truth
/// at the held speeds (the bag's `state` topic carries it per message).
fn labels_yaml(job: &Job, setup: &RigSetup, duration: f64) -> String {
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
    for (k, v) in &job.values {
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
    out
}

/// Write `text` to `path` through a temporary file and a rename, so that
/// several processes writing the same index never leave a torn file.
fn write_atomically(path: &Path, text: &str, tag: usize) -> Result<(), String> {
    let tmp = path.with_extension(format!("csv.tmp{}-{tag}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Run one job into `out`.
fn run_job(campaign: &Campaign, job: &Job, out: &Path, ns: &str) -> Result<(), String> {
    let setup = campaign.setup(job)?;
    let scenario = campaign.scenario(job)?;
    let dir = out.join(job.bag());
    if dir.exists() {
        // A rerun (a requeued array task, a failed job) replaces the job's
        // own bag folder, and nothing that is not one.
        let is_bag = dir.join("metadata.yaml").exists()
            || std::fs::read_dir(&dir).is_ok_and(|mut d| d.next().is_none());
        if !is_bag {
            return Err(format!(
                "job {}: {} exists and is not a bag folder of this campaign",
                job.index,
                dir.display()
            ));
        }
        std::fs::remove_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    record_bag(&setup, &scenario, &dir, ns, |_| {})
        .map_err(|e| format!("job {}: {e}", job.index))?;
    let labels = dir.join("labels.yaml");
    std::fs::write(&labels, labels_yaml(job, &setup, campaign.duration))
        .map_err(|e| format!("{}: {e}", labels.display()))
}

/// Run `campaign`.
pub fn campaign(args: &CampaignArgs) -> Result<(), String> {
    let campaign = Campaign::from_file(&args.file)?;
    let index = campaign.index_csv();
    if args.list {
        print!("{index}");
        return Ok(());
    }
    let selected: Vec<Job> = match args.index {
        Some(i) => vec![campaign.job(i).ok_or_else(|| {
            format!(
                "--index {i}: the campaign has jobs 0 to {}",
                campaign.len().saturating_sub(1)
            )
        })?],
        None => campaign.jobs().collect(),
    };
    if args.jobs == 0 {
        return Err("--jobs must be at least 1".to_string());
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("--out {}: {e}", args.out.display()))?;
    write_atomically(&args.out.join("index.csv"), &index, args.index.unwrap_or(0))?;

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
    let started = Instant::now();
    let next = AtomicUsize::new(0);
    let errors = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..args.jobs.min(selected.len()) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(job) = selected.get(i) else { break };
                if let Err(e) = run_job(&campaign, job, &args.out, &args.ns) {
                    errors.lock().unwrap_or_else(|p| p.into_inner()).push(e);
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
    let wall = started.elapsed().as_secs_f64();
    println!(
        "campaign: {} job(s) into {} in {wall:.2} s ({:.1} jobs/min, {} at once)",
        selected.len() - errors.len(),
        args.out.display(),
        selected.len() as f64 / (wall / 60.0).max(1e-9),
        args.jobs
    );
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("\n"))
    }
}
