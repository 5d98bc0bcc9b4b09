//! `rotor-rig record --scenario FILE --out DIR`: run a scenario as fast as
//! possible through the node's own tick ([`rotor_session::session::RigSession`])
//! and write what the node would publish into a rosbag2 bag (MCAP storage,
//! `DIR/DIR_0.mcap` + `DIR/metadata.yaml`), without DDS.
//!
//! The bag itself is [`ros2_glue::bag`]'s (each message serialized as
//! ROS 2 CDR, little endian, encapsulation header 00 01 00 00); this module
//! gives it the node's topics, their `.msg` schemas and QoS, and is the
//! session's [`Outputs`] sink. Stamps and log times are simulated time
//! (ns), as the node stamps when it is not paced to the wall clock. The
//! ticks are the node's: `node.tick_period_s` of simulated time each,
//! /clock at the end of each tick.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ros2_glue::bag::{
    self, BagError, BagOptions, BagSummary, BagWriter, OfferedQos, TopicId, TopicSpec,
};
use rotor_measurement::Quantity;
use rotor_scenario::Scenario;
use rotor_session::diagnosis::RigTruth;
use rotor_session::interface::{Clock, RigState, SampleBlock, Topic};
use rotor_session::session::{Outputs, RigSession};
use rotor_session::RigSetup;
use serde::Serialize;

/// Arguments of `record`.
#[derive(Args)]
pub struct RecordArgs {
    /// Scenario: a built-in name (runup, fault_onset, sfd_switching, sfd_on_at_resonance) or a YAML file.
    #[arg(long)]
    pub scenario: String,
    /// Bag folder to create (its missing parents too); it must not exist,
    /// unless --force.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the bag folder --out if it exists (only a folder that holds
    /// nothing but a bag: metadata.yaml and .mcap files).
    #[arg(long)]
    pub force: bool,
    /// Rig when the scenario names none: a preset or a YAML configuration.
    #[arg(long, default_value = "defect")]
    pub preset: String,
    /// Override a configuration value by its dotted path, after the
    /// scenario's `set:` (as `-p NAME:=VALUE` on the node). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Namespace of the topics (the node's, default /rig).
    #[arg(long, default_value = "/rig")]
    pub ns: String,
    /// No progress bar and no summary.
    #[arg(long)]
    pub quiet: bool,
}

const SAMPLE_BLOCK_MSG: &str = include_str!("../../../msg/msg/SampleBlock.msg");
const RIG_STATE_MSG: &str = include_str!("../../../msg/msg/RigState.msg");
const RIG_TRUTH_MSG: &str = include_str!("../../../msg/msg/RigTruth.msg");
const DEFECT_TRUTH_MSG: &str = include_str!("../../../msg/msg/DefectTruth.msg");

/// The `ros2msg` schema of a topic's type: its definition, then each
/// dependency under `MSG: pkg/Type`, separated as rosbag2 does.
pub fn schema(topic: Topic) -> String {
    let time = ("builtin_interfaces/Time", bag::BUILTIN_INTERFACES_TIME);
    let header = ("std_msgs/Header", bag::STD_MSGS_HEADER);
    match topic {
        Topic::Displacement | Topic::Acceleration => {
            bag::ros2msg_schema(SAMPLE_BLOCK_MSG, &[header, time])
        }
        Topic::State => bag::ros2msg_schema(RIG_STATE_MSG, &[header, time]),
        Topic::Clock => bag::ros2msg_schema(bag::ROSGRAPH_MSGS_CLOCK, &[time]),
        Topic::Truth => bag::ros2msg_schema(
            RIG_TRUTH_MSG,
            &[
                header,
                time,
                ("rotor_rig_msgs/DefectTruth", DEFECT_TRUTH_MSG),
            ],
        ),
    }
}

/// The QoS the node offers on `topic`.
pub fn qos(topic: Topic) -> OfferedQos {
    if topic.reliable() {
        OfferedQos::reliable(topic.depth())
    } else {
        OfferedQos::best_effort(topic.depth())
    }
}

/// The bag being written: an [`Outputs`] sink. A write that fails is kept
/// in `error` (a sink cannot return it) and stops further writes.
struct BagSink {
    bag: BagWriter,
    /// The bag's topic of each of [`Topic::ALL`].
    ids: Vec<(Topic, TopicId)>,
    error: Option<BagError>,
}

impl BagSink {
    fn write<T: Serialize>(&mut self, topic: Topic, stamp_ns: i64, msg: &T) {
        if self.error.is_some() {
            return;
        }
        let t = u64::try_from(stamp_ns).unwrap_or(0);
        let (_, id) = *self
            .ids
            .iter()
            .find(|(k, _)| *k == topic)
            .expect("every topic has a channel");
        if let Err(e) = self.bag.write(id, t, msg) {
            self.error = Some(e);
        }
    }
}

impl Outputs for BagSink {
    fn block(&mut self, topic: Topic, _quantity: Quantity, msg: SampleBlock) {
        self.write(topic, msg.header.stamp.to_nanos(), &msg);
    }
    fn state(&mut self, msg: RigState) {
        self.write(Topic::State, msg.header.stamp.to_nanos(), &msg);
    }
    fn clock(&mut self, msg: Clock) {
        self.write(Topic::Clock, msg.clock.to_nanos(), &msg);
    }
    fn truth(&mut self, msg: RigTruth) {
        self.write(Topic::Truth, msg.header.stamp.to_nanos(), &msg);
    }
}

fn full_name(ns: &str, topic: Topic) -> String {
    let name = topic.name();
    if name.starts_with('/') {
        name.to_string()
    } else {
        format!("{}/{name}", ns.trim_end_matches('/'))
    }
}

/// The whole rig file of a scenario (its `rig:` or `--preset`, its `set:`,
/// then `--set`), errors naming the scenario's line.
fn scenario_setup(
    scenario: &Scenario,
    default_rig: &str,
    extra: &[(String, String)],
) -> Result<RigSetup, String> {
    scenario
        .rig_with(default_rig, extra, RigSetup::load)
        .map_err(|e| e.to_string())
}

/// Steps a scenario runs on rig `setup`.
pub fn scenario_steps(setup: &RigSetup, scenario: &Scenario) -> Result<u64, String> {
    let session = RigSession::new(setup, Some(scenario), 0).map_err(|e| e.to_string())?;
    Ok(session.scenario_remaining_steps().unwrap_or(0))
}

/// Run `scenario` on rig `setup` through the node's tick and write the
/// node's topics (in namespace `ns`) into a new bag folder `dir`;
/// `progress` hears the steps done after each tick. Everything in the bag
/// is a function of the rig and the scenario (simulated-time stamps, no
/// wall clock, no host), so the same inputs give the same bytes. Returns
/// the bag's summary and the steps run.
pub fn record_bag(
    setup: &RigSetup,
    scenario: &Scenario,
    dir: &Path,
    ns: &str,
    mut progress: impl FnMut(u64),
) -> Result<(BagSummary, u64), String> {
    let mut session = RigSession::new(setup, Some(scenario), 0).map_err(|e| e.to_string())?;
    let options = BagOptions::new(concat!("rotor-rig ", env!("CARGO_PKG_VERSION")));
    let mut bag = BagWriter::create(dir, &options).map_err(|e| match e {
        BagError::Exists { .. } | BagError::NoFolderName { .. } | BagError::CreateDir { .. } => {
            format!("--out {e}")
        }
        e => e.to_string(),
    })?;
    let mut ids = Vec::new();
    for topic in Topic::ALL {
        let schema = schema(topic);
        let id = bag
            .add_topic(&TopicSpec {
                name: &full_name(ns, topic),
                type_name: topic.type_name(),
                schema: &schema,
                qos: qos(topic),
            })
            .map_err(|e| e.to_string())?;
        ids.push((topic, id));
    }
    let mut sink = BagSink {
        bag,
        ids,
        error: None,
    };
    let tick_s = setup.node.tick_period_s;
    let mut done = 0_u64;
    // The node's tick, as fast as possible: a step loop outside
    // rotor_session only in that it picks the tick lengths (the last one
    // cut to the scenario's end) and reports progress.
    while let Some(left) = session.scenario_remaining_steps().filter(|&n| n > 0) {
        let steps = session.steps_for(tick_s).min(left).max(1);
        session.tick(steps, &mut sink).map_err(|e| {
            format!(
                "{e} (the node would reset; a recording stops here, at run time {:.6} s)",
                session.sim().time()
            )
        })?;
        if let Some(e) = sink.error.take() {
            return Err(e.to_string());
        }
        done += steps;
        progress(done);
    }
    let summary = sink.bag.finish().map_err(|e| e.to_string())?;
    Ok((summary, done))
}

/// `--force`: remove `dir` when it holds a bag and nothing else, so that
/// a mistyped --out cannot delete anything else.
fn remove_bag_folder(dir: &std::path::Path) -> Result<(), String> {
    let refuse = |why: String| {
        format!(
            "--out {}: --force replaces a bag folder only: {why}",
            dir.display()
        )
    };
    if !dir.is_dir() {
        return Err(refuse("not a folder".into()));
    }
    let entries = std::fs::read_dir(dir).map_err(|e| refuse(e.to_string()))?;
    for entry in entries {
        let entry = entry.map_err(|e| refuse(e.to_string()))?;
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_bag_file = path.is_file() && (name == "metadata.yaml" || name.ends_with(".mcap"));
        if !is_bag_file {
            return Err(refuse(format!("it holds `{name}`")));
        }
    }
    std::fs::remove_dir_all(dir).map_err(|e| refuse(e.to_string()))
}

/// Run `record`.
pub fn record(args: &RecordArgs) -> Result<(), String> {
    let mut pairs = Vec::new();
    for item in &args.overrides {
        let (k, v) = item
            .split_once('=')
            .ok_or_else(|| format!("--set `{item}`: expected KEY=VALUE"))?;
        pairs.push((k.trim().to_string(), v.trim().to_string()));
    }
    let scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let setup = scenario_setup(&scenario, &args.preset, &pairs)?;
    let dir = &args.out;
    if args.force && dir.exists() {
        remove_bag_folder(dir)?;
        if !args.quiet {
            errln!(
                "rotor-rig: --force: removed the existing bag {}",
                dir.display()
            );
        }
    }
    let total = scenario_steps(&setup, &scenario)?;
    let bar = if !args.quiet && std::io::stderr().is_terminal() {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} record [{bar:40}] {percent:>3}% {msg} eta {eta}")
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
    );
    let dt = setup.rig.solver.time_step;
    let started = Instant::now();
    let (summary, done) = record_bag(&setup, &scenario, dir, &args.ns, |done| {
        bar.set_position(done);
        let wall = started.elapsed().as_secs_f64();
        if wall > 0.0 {
            bar.set_message(format!(
                "{:.2} / {:.2} s sim, {:.1}x real time",
                done as f64 * dt,
                total as f64 * dt,
                done as f64 * dt / wall
            ));
        }
    })?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let sim_s = done as f64 * dt;
    if !args.quiet {
        errln!("rotor-rig: wrote bag {}", dir.display());
        outln!(
            "record: {} ({}, {sim_s:.3} s simulated in {wall:.3} s wall: {:.1}x real time)",
            dir.display(),
            scenario.source,
            sim_s / wall.max(1e-9)
        )?;
        for t in &summary.topics {
            outln!("record: {}: {} messages", t.name, t.count)?;
        }
    }
    Ok(())
}
