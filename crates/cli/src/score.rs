//! `rotor-rig score --truth BAG_OR_CAMPAIGN [--reports BAG_OR_FOLDER]
//! [--out DIR]`: recorded fault reports scored against recorded truth by
//! [`rotor_scoring`]'s definitions (README, "Scoring a detector").
//!
//! The truth is `<ns>/truth` (`RigTruth`) of a bag, or of every job bag of a
//! campaign folder (`index.csv` and `job_I/`); the reports are
//! `<ns>/fault_reports` (`FaultReport`) of the `--reports` bag, of
//! `--reports`'s bag of the same job name for a campaign, or of the truth
//! bag itself when `--reports` is left out (a live recording of the rig and
//! a detector holds both). A message that does not decode, or names an
//! unknown location, is left out with a line on stderr and counted.
//!
//! Prints one row per job and the summary; with `--out`, writes
//! `DIR/scores.csv` and `DIR/summary.json` (what `evaluate` writes too).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use ros2_glue::bag_read::{from_cdr, Bag};
use rotor_scoring::{score_job, summarize, JobScore, Report, Summary, TruthSummary};
use rotor_session::diagnosis::{FaultReport, RigTruth};

/// Arguments of `score`.
#[derive(Args)]
pub struct ScoreArgs {
    /// The truth: a bag folder, or a campaign folder (index.csv, job_I/).
    #[arg(long)]
    pub truth: PathBuf,
    /// The reports: a bag, or for a campaign a folder with a bag per job
    /// (same names); default: the truth bags themselves.
    #[arg(long)]
    pub reports: Option<PathBuf>,
    /// Write scores.csv and summary.json into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Namespace of the rig's topics.
    #[arg(long, default_value = "/rig")]
    pub ns: String,
}

/// The scores of a set of jobs, with the matrix values of each.
#[derive(Debug, Clone, Default)]
pub struct ScoreTable {
    /// Matrix keys, in campaign order.
    pub keys: Vec<String>,
    /// Per job: its index, its value of each key, its score.
    pub rows: Vec<(u64, Vec<String>, JobScore)>,
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.3}"))
}

impl ScoreTable {
    /// `scores.csv`: `job`, one column per matrix key, `faulty`,
    /// `detected`, `delay_s` (empty when not detected),
    /// `location_correct`, `false_alarm`.
    pub fn csv(&self) -> String {
        let mut out = String::from("job");
        for k in &self.keys {
            let _ = write!(out, ",{k}");
        }
        out.push_str(",faulty,detected,delay_s,location_correct,false_alarm\n");
        for (job, values, s) in &self.rows {
            let _ = write!(out, "{job}");
            for v in values {
                let _ = write!(out, ",{v}");
            }
            let _ = writeln!(
                out,
                ",{},{},{},{},{}",
                s.faulty,
                s.detected,
                s.delay_s.map_or(String::new(), |d| format!("{d:?}")),
                s.location_correct,
                s.false_alarm
            );
        }
        out
    }

    /// The summary of every row.
    pub fn summary(&self) -> Summary {
        summarize(self.rows.iter().map(|(_, _, s)| s))
    }

    /// The rows and the summary as a text table.
    pub fn text(&self) -> String {
        // Each matrix column as wide as its key or its widest value.
        let widths: Vec<usize> = self
            .keys
            .iter()
            .enumerate()
            .map(|(i, k)| {
                self.rows
                    .iter()
                    .filter_map(|(_, values, _)| values.get(i).map(String::len))
                    .fold(k.len(), usize::max)
            })
            .collect();
        let mut out = String::from("job");
        for (k, w) in self.keys.iter().zip(&widths) {
            let _ = write!(out, "  {k:>w$}");
        }
        out.push_str("  faulty  detected  delay_s  location  false_alarm  reports\n");
        for (job, values, s) in &self.rows {
            let _ = write!(out, "{job:>3}");
            for (v, w) in values.iter().zip(&widths) {
                let _ = write!(out, "  {v:>w$}");
            }
            let _ = writeln!(
                out,
                "  {:>6}  {:>8}  {:>7}  {:>8}  {:>11}  {:>7}",
                yes(s.faulty),
                yes(s.detected),
                opt(s.delay_s),
                if s.detected {
                    yes(s.location_correct)
                } else {
                    ""
                },
                yes(s.false_alarm),
                s.reports
            );
        }
        let m = self.summary();
        let rate = |r: Option<f64>| r.map_or("n/a".to_string(), |x| format!("{:.0} %", 100.0 * x));
        let _ = writeln!(
            out,
            "detection {} ({}/{})  false alarms {} ({}/{})  location {} ({}/{})  median delay {} s",
            rate(m.detection_rate),
            m.detected,
            m.faulty_jobs,
            rate(m.false_alarm_rate),
            m.false_alarms,
            m.healthy_stretch_jobs,
            rate(m.location_accuracy),
            m.location_correct,
            m.detected,
            m.median_delay_s
                .map_or("n/a".to_string(), |d| format!("{d:.3}")),
        );
        out
    }

    /// Write `scores.csv` and `summary.json` into `dir` (created).
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let csv = dir.join("scores.csv");
        std::fs::write(&csv, self.csv()).map_err(|e| format!("{}: {e}", csv.display()))?;
        let json = dir.join("summary.json");
        let text = serde_json::to_string_pretty(&self.summary()).map_err(|e| e.to_string())?;
        std::fs::write(&json, text + "\n").map_err(|e| format!("{}: {e}", json.display()))?;
        errln!("score: wrote {} and {}", csv.display(), json.display());
        Ok(())
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The truth of a bag, from `<ns>/truth`; an unreadable message is left
/// out and counted in `skipped`.
pub fn truth_of(bag: &Bag, ns: &str, skipped: &mut usize) -> Result<TruthSummary, String> {
    let topic = format!("{}/truth", ns.trim_end_matches('/'));
    let mut truth = TruthSummary::default();
    for m in bag.messages_of(&topic) {
        match from_cdr::<RigTruth>(&m.data)
            .map_err(|e| e.to_string())
            .and_then(|t| t.sample().map_err(|e| e.to_string()))
        {
            Ok(sample) => truth.observe(&sample),
            Err(e) => {
                errln!("score: {topic} at {} ns left out: {e}", m.log_time_ns);
                *skipped += 1;
            }
        }
    }
    if truth.start_ns.is_none() {
        return Err(format!("no readable {topic} message in the truth bag"));
    }
    Ok(truth)
}

/// The fault reports of a bag, from `<ns>/fault_reports`, in the order
/// recorded; an unreadable one is left out and counted in `skipped`.
pub fn reports_of(bag: &Bag, ns: &str, skipped: &mut usize) -> Vec<Report> {
    let topic = format!("{}/fault_reports", ns.trim_end_matches('/'));
    let mut out = Vec::new();
    for m in bag.messages_of(&topic) {
        match from_cdr::<FaultReport>(&m.data)
            .map_err(|e| e.to_string())
            .and_then(|r| r.report().map_err(|e| e.to_string()))
        {
            Ok(r) => out.push(r),
            Err(e) => {
                errln!("score: {topic} at {} ns left out: {e}", m.log_time_ns);
                *skipped += 1;
            }
        }
    }
    out
}

fn read(dir: &Path) -> Result<Bag, String> {
    Bag::read(dir).map_err(|e| e.to_string())
}

/// Score one job: truth bag and reports bag (the same bag when equal).
pub fn score_bags(
    truth: &Path,
    reports: &Path,
    ns: &str,
    skipped: &mut usize,
) -> Result<JobScore, String> {
    let truth_bag = read(truth)?;
    let t = truth_of(&truth_bag, ns, skipped).map_err(|e| format!("{}: {e}", truth.display()))?;
    let r = if reports == truth {
        reports_of(&truth_bag, ns, skipped)
    } else {
        reports_of(&read(reports)?, ns, skipped)
    };
    Ok(score_job(&t, &r))
}

/// A row of a campaign's `index.csv`: the job, its bag folder, its values.
pub type IndexRow = (usize, String, Vec<String>);

/// A campaign folder's `index.csv`: the matrix keys, and its rows.
pub fn read_index(dir: &Path) -> Result<(Vec<String>, Vec<IndexRow>), String> {
    let path = dir.join("index.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    if header.len() < 2 || header[0] != "job" || header[1] != "bag" {
        return Err(format!(
            "{}: not a campaign index (job,bag,…)",
            path.display()
        ));
    }
    let keys = header[2..].iter().map(|s| s.to_string()).collect();
    let mut jobs = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let job = cells[0]
            .parse()
            .ok()
            .filter(|_| cells.len() == header.len())
            .ok_or_else(|| format!("{}:{}: bad row `{line}`", path.display(), n + 2))?;
        jobs.push((
            job,
            cells[1].to_string(),
            cells[2..].iter().map(|s| s.to_string()).collect(),
        ));
    }
    Ok((keys, jobs))
}

/// Run `score`.
pub fn score(args: &ScoreArgs) -> Result<(), String> {
    let mut skipped = 0;
    let mut table = ScoreTable::default();
    if args.truth.join("index.csv").is_file() {
        let (keys, jobs) = read_index(&args.truth)?;
        table.keys = keys;
        for (job, bag, values) in jobs {
            let truth = args.truth.join(&bag);
            if !truth.exists() {
                errln!("score: job {job}: {} not there, left out", truth.display());
                continue;
            }
            let reports = args
                .reports
                .as_ref()
                .map_or(truth.clone(), |r| r.join(&bag));
            let s = score_bags(&truth, &reports, &args.ns, &mut skipped)
                .map_err(|e| format!("job {job}: {e}"))?;
            table.rows.push((job as u64, values, s));
        }
    } else {
        let reports = args.reports.clone().unwrap_or(args.truth.clone());
        let s = score_bags(&args.truth, &reports, &args.ns, &mut skipped)?;
        table.rows.push((0, Vec::new(), s));
    }
    if skipped > 0 {
        errln!("score: {skipped} message(s) left out (unreadable)");
    }
    outln!("{}", table.text().trim_end())?;
    if let Some(dir) = &args.out {
        table.write(dir)?;
    }
    Ok(())
}
