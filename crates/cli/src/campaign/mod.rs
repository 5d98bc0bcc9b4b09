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

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ros2_glue::ros_args::checked_namespace;
use rotor_model::input_file::read_input_file;
use serde::{Deserialize, Serialize};

use crate::campaign_regimes::{self as regimes, SNAPSHOT_KEY};
use crate::output_folder::{self, Final, Partial};
use crate::record::{record_bag, RecordError};
use labels::labels_yaml;

mod labels;
mod plan;

pub use plan::{Campaign, Job};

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
    partial
        .commit(&output_folder::written_entries(&recorded.summary))
        .map_err(failed)?;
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
