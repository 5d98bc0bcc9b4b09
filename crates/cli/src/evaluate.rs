//! `rotor-rig evaluate CAMPAIGN.yaml --detector "CMD" --out DIR [--rate R]
//! [--index I]`: a diagnosis node scored on a whole campaign.
//!
//! For each job (campaign order, or exactly `--index I`):
//!
//! 1. its bag `DIR/job_I` is recorded as `campaign` records it, unless it
//!    is there;
//! 2. CMD is started (`sh -c "CMD --ros-args -p use_sim_time:=true"`, its
//!    own process group) on a private graph: its own `ROS_DOMAIN_ID`
//!    (`--domain` D + I mod (233 − D)), which evaluate joins too; run evaluate in
//!    a network namespace (`unshare -n`, as `tests/ros/run.sh`) to keep
//!    the whole graph on loopback;
//! 3. once CMD subscribes to a played topic and its subscriptions have
//!    not changed for 2 s (at most `--startup-timeout` s), the graph is
//!    checked: a detector that subscribes to `<ns>/truth` (a reader of it
//!    among the graph's discovered readers) is refused, the topic named;
//!    it is checked again until the job ends;
//! 4. the bag is played (everything but `<ns>/truth`) at R× recorded time,
//!    with `/clock`; the reports on `<ns>/fault_reports` are recorded into
//!    `DIR/reports/job_I` (a bag) until `--grace` s after the last message;
//! 5. CMD is stopped (SIGINT, SIGKILL 5 s later) and the job scored
//!    ([`rotor_scoring`]) against its bag's `<ns>/truth`.
//!
//! Each job's score is kept in `DIR/scores/job_I.json`; every run rebuilds
//! `DIR/scores.csv` (`job`, one column per matrix key, `faulty`, `detected`,
//! `delay_s`, `location_correct`, `false_alarm`) and `DIR/summary.json` from
//! the rows there, so array tasks sharing `DIR` add up, and prints the
//! table.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use clap::Args;
use ros2_client::{Context, Node, NodeName, NodeOptions};
use ros2_glue::bag::{self, BagOptions, BagWriter, OfferedQos, TopicSpec};
use ros2_glue::bag_read::Bag;
use ros2_glue::inbox::Inbound;
use ros2_glue::replay::Player;
use ros2_glue::ros_env::{DiscoveryConfig, DiscoveryRange};
use rotor_scoring::{score_job, JobScore, Report};
use rotor_session::diagnosis::FaultReport;

use crate::campaign::{Campaign, CampaignArgs, Job};
use crate::score::{truth_of, ScoreTable};

/// Arguments of `evaluate`.
#[derive(Args)]
pub struct EvaluateArgs {
    /// The campaign file.
    pub campaign: PathBuf,
    /// The detector's command line (run by `sh -c`, ROS arguments appended).
    #[arg(long)]
    pub detector: String,
    /// Output folder: the bags, reports, scores.
    #[arg(long)]
    pub out: PathBuf,
    /// Play at R× the recorded time (0: as fast as the subscribers allow).
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Evaluate exactly job I (0-based).
    #[arg(long)]
    pub index: Option<u64>,
    /// First ROS domain id of the private graphs (job I uses D + I mod
    /// (233 − D)).
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u16).range(0..=232))]
    pub domain: u16,
    /// Wall seconds to wait for the detector to subscribe.
    #[arg(long, default_value_t = 30.0)]
    pub startup_timeout: f64,
    /// Wall seconds to keep listening for reports after the bag ends.
    #[arg(long, default_value_t = 1.5)]
    pub grace: f64,
    /// Namespace of the rig's topics.
    #[arg(long, default_value = "/rig")]
    pub ns: String,
}

const FAULT_REPORT_MSG: &str = include_str!("../../../msg/msg/FaultReport.msg");
const MSG_PACKAGE: &str = "rotor_rig_msgs";
/// How long the detector's subscriptions must stay as they are before the
/// bag starts.
const READY_STABLE: Duration = Duration::from_secs(2);

/// The detector's process group; stopped when dropped.
struct Detector {
    child: Child,
}

impl Detector {
    fn start(cmd: &str, domain: u16) -> Result<Self, String> {
        use std::os::unix::process::CommandExt;
        let line = format!("{cmd} --ros-args -p use_sim_time:=true");
        let child = Command::new("sh")
            .arg("-c")
            .arg(&line)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdin(Stdio::null())
            .process_group(0)
            .spawn()
            .map_err(|e| format!("--detector `{cmd}`: {e}"))?;
        Ok(Self { child })
    }

    /// Still running?
    fn running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// SIGINT to the group, then SIGKILL after 5 s.
    fn stop(&mut self) {
        let group = format!("-{}", self.child.id());
        let signal = |sig: &str| {
            let _ = Command::new("kill")
                .args([sig, "--", &group])
                .stderr(Stdio::null())
                .status();
        };
        signal("-INT");
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(5) {
            if !self.running() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        signal("-KILL");
        let _ = self.child.wait();
    }
}

impl Drop for Detector {
    fn drop(&mut self) {
        if self.running() {
            self.stop();
        }
    }
}

fn full(ns: &str, name: &str) -> String {
    format!("{}/{name}", ns.trim_end_matches('/'))
}

/// The reports of one job, decoded and written into a bag as they come.
struct ReportLog {
    reports: Vec<Report>,
    bag: BagWriter,
    topic: bag::TopicId,
    unreadable: usize,
}

impl ReportLog {
    fn take(&mut self, inbound: Vec<Inbound<FaultReport>>) -> Result<(), String> {
        for m in inbound {
            match m {
                Inbound::Message(r) => match r.report() {
                    Ok(report) => {
                        let t = u64::try_from(report.stamp_ns).unwrap_or(0);
                        self.bag
                            .write(self.topic, t, &r)
                            .map_err(|e| e.to_string())?;
                        self.reports.push(report);
                    }
                    Err(e) => {
                        errln!("evaluate: report left out: {e}");
                        self.unreadable += 1;
                    }
                },
                Inbound::Unreadable(why) => {
                    errln!("evaluate: {why}");
                    self.unreadable += 1;
                }
                // Every report counts: one the reader could not hold is lost.
                Inbound::ReplacedByNewer(n) => {
                    errln!("evaluate: {n} report(s) lost (the reader's history was full)");
                    self.unreadable += usize::try_from(n).unwrap_or(usize::MAX);
                }
            }
        }
        Ok(())
    }
}

/// Refuse a detector that subscribes to the truth: a reader of `topic`
/// in the graph (evaluate itself reads no truth).
fn check_truth(node: &Node, topic: &str) -> Result<(), String> {
    match node.subscription_count(topic) {
        0 => Ok(()),
        n => Err(format!(
            "the detector subscribes to {topic} (the ground truth; {n} subscription(s)): refused"
        )),
    }
}

/// Evaluate one job on a graph of domain `domain`; returns its score.
async fn run_one(
    args: &EvaluateArgs,
    job: &Job,
    bag_dir: &Path,
    domain: u16,
) -> Result<JobScore, String> {
    let bag = Bag::read(bag_dir).map_err(|e| e.to_string())?;
    let truth_topic = full(&args.ns, "truth");
    let reports_topic = full(&args.ns, "fault_reports");
    let mut skipped = 0;
    let truth = truth_of(&bag, &args.ns, &mut skipped)
        .map_err(|e| format!("{}: {e}", bag_dir.display()))?;

    let context = DiscoveryConfig {
        domain_id: domain,
        range: DiscoveryRange::Localhost,
    }
    .build_context()
    .map_err(|e| e.to_string())?;
    let mut node = evaluator_node(&context)?;
    let player = Player::new(&mut node, &bag, std::slice::from_ref(&truth_topic))
        .map_err(|e| e.to_string())?;
    let mut inbox = {
        let ros = ros2_glue::ros_args::RosArgs::default();
        let mut e =
            ros2_glue::endpoints::Endpoints::new(&mut node, &ros, "rotor_rig_evaluate", "/");
        e.inbox::<FaultReport>(&reports_topic, MSG_PACKAGE, "FaultReport", 100)
            .map_err(|e| e.to_string())?
    };
    let reports_dir = args.out.join("reports").join(job.bag());
    if reports_dir.exists() {
        std::fs::remove_dir_all(&reports_dir)
            .map_err(|e| format!("{}: {e}", reports_dir.display()))?;
    }
    let mut writer = BagWriter::create(&reports_dir, &BagOptions::new("rotor-rig evaluate"))
        .map_err(|e| e.to_string())?;
    let schema = bag::ros2msg_schema(
        FAULT_REPORT_MSG,
        &[
            ("std_msgs/Header", bag::STD_MSGS_HEADER),
            ("builtin_interfaces/Time", bag::BUILTIN_INTERFACES_TIME),
        ],
    );
    let topic = writer
        .add_topic(&TopicSpec {
            name: &reports_topic,
            type_name: "rotor_rig_msgs/msg/FaultReport",
            schema: &schema,
            qos: OfferedQos::reliable(100),
        })
        .map_err(|e| e.to_string())?;
    let mut log = ReportLog {
        reports: Vec::new(),
        bag: writer,
        topic,
        unreadable: 0,
    };

    let mut detector = Detector::start(&args.detector, domain)?;
    // Ready: the detector has subscribed to a played topic, and what it
    // subscribes to has not changed for READY_STABLE (discovery has shown
    // all of its readers). Counted from the graph (discovered readers by
    // topic name): /clock is left out, every node reads it.
    let watched: Vec<String> = player
        .topics()
        .filter(|t| *t != "/clock")
        .map(str::to_string)
        .collect();
    let readers = |node: &Node| -> Vec<usize> {
        watched.iter().map(|t| node.subscription_count(t)).collect()
    };
    let start = Instant::now();
    let limit = Duration::from_secs_f64(args.startup_timeout);
    let mut seen = readers(&node);
    let mut stable_since = Instant::now();
    loop {
        if !detector.running() {
            return Err(format!(
                "job {}: the detector exited before subscribing",
                job.index
            ));
        }
        let now = readers(&node);
        if now != seen {
            seen = now;
            stable_since = Instant::now();
        } else if seen.iter().any(|n| *n > 0) && stable_since.elapsed() >= READY_STABLE {
            break;
        }
        if start.elapsed() > limit {
            return Err(format!(
                "job {}: the detector subscribed to none of the bag's topics in {} s",
                job.index, args.startup_timeout
            ));
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    check_truth(&node, &truth_topic)?;

    let play = player.play(&bag, args.rate);
    tokio::pin!(play);
    let mut poll = tokio::time::interval(Duration::from_millis(20));
    let played = loop {
        tokio::select! {
            result = &mut play => break result.map_err(|e| e.to_string())?,
            _ = poll.tick() => {
                log.take(inbox.poll())?;
                check_truth(&node, &truth_topic)?;
            }
        }
    };
    let end = Instant::now();
    while end.elapsed() < Duration::from_secs_f64(args.grace) {
        log.take(inbox.poll())?;
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    detector.stop();
    let ReportLog {
        reports,
        bag: writer,
        unreadable,
        ..
    } = log;
    writer.finish().map_err(|e| e.to_string())?;
    let n: u64 = played.published.values().sum();
    errln!(
        "evaluate: job {}: played {n} messages, {} report(s), {unreadable} unreadable",
        job.index,
        reports.len()
    );
    // The endpoints go before the node, the node before the context
    // (reverse order of declaration).
    Ok(score_job(&truth, &reports))
}

fn evaluator_node(context: &Context) -> Result<Node, String> {
    let name = NodeName::new("/", "rotor_rig_evaluate").map_err(|e| e.to_string())?;
    let mut node = context
        .new_node(name, NodeOptions::new().enable_rosout(false))
        .map_err(|e| format!("node /rotor_rig_evaluate: {e:?}"))?;
    let spinner = node.spinner().map_err(|e| format!("spinner: {e:?}"))?;
    tokio::spawn(async move {
        if let Err(e) = spinner.spin().await {
            errln!("rotor-rig: spinner ended: {e:?}");
        }
    });
    Ok(node)
}

/// A job's row file.
fn row_path(out: &Path, job: &Job) -> PathBuf {
    out.join("scores").join(format!("{}.json", job.bag()))
}

/// Rebuild the table from the row files of every job of `campaign`.
fn table(out: &Path, campaign: &Campaign) -> Result<ScoreTable, String> {
    let keys = campaign
        .job(0)
        .map(|j| j.values.into_iter().map(|(k, _)| k).collect())
        .unwrap_or_default();
    let mut t = ScoreTable {
        keys,
        rows: Vec::new(),
    };
    for job in campaign.jobs() {
        let path = row_path(out, &job);
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let score: JobScore =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        t.rows.push((
            job.index,
            job.values.iter().map(|(_, v)| v.clone()).collect(),
            score,
        ));
    }
    Ok(t)
}

/// Run `evaluate`.
pub fn evaluate(args: &EvaluateArgs) -> Result<(), String> {
    if !(args.rate.is_finite() && args.rate >= 0.0) {
        return Err(format!("--rate {}: must be finite and >= 0", args.rate));
    }
    let campaign = Campaign::from_file(&args.campaign)?;
    let jobs: Vec<Job> = match args.index {
        Some(i) => vec![campaign.job(i).ok_or_else(|| {
            format!(
                "--index {i}: the campaign has jobs 0 to {}",
                campaign.len().saturating_sub(1)
            )
        })?],
        None => campaign.jobs().collect(),
    };
    std::fs::create_dir_all(args.out.join("scores"))
        .map_err(|e| format!("--out {}: {e}", args.out.display()))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("tokio runtime: {e}"))?;
    for job in &jobs {
        // Recorded by `campaign` itself (its folder marker, index.csv, a
        // complete job skipped, a partial one redone), so that the truth
        // bags of an evaluation are a campaign's.
        crate::campaign::campaign(&CampaignArgs {
            file: args.campaign.clone(),
            out: args.out.clone(),
            jobs: 1,
            index: Some(job.index),
            list: false,
            redo: false,
            ns: args.ns.clone(),
        })?;
        let bag_dir = args.out.join(job.bag());
        // Domains D, D+1, … up to 232 (ROS 2's last), then round again.
        let span = 233 - usize::from(args.domain);
        let domain = args.domain + (job.index % span as u64) as u16;
        let started = Instant::now();
        let score = runtime.block_on(run_one(args, job, &bag_dir, domain))?;
        errln!(
            "evaluate: job {} scored in {:.1} s wall",
            job.index,
            started.elapsed().as_secs_f64()
        );
        let path = row_path(&args.out, job);
        let text = serde_json::to_string(&score).map_err(|e| e.to_string())?;
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let t = table(&args.out, &campaign)?;
    outln!("{}", t.text().trim_end())?;
    t.write(&args.out)
}
