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
    self, BagError, BagOptions, BagSummary, BagWriter, Durability, OfferedQos, TopicId, TopicSpec,
};
use ros2_glue::ros_args::checked_namespace;
use ros2_glue::serialized::CDR_LE_HEADER;
use rotor_measurement::SensorSet;
use rotor_scenario::{GroundTruth, Scenario};
use rotor_session::diagnosis::RigTruth;
use rotor_session::interface::{Clock, MessageType, RigState, SampleBlock, Topic, TopicQos};
use rotor_session::session::{Outputs, RigSession};
use rotor_session::RigSetup;
use serde::Serialize;

use crate::output_folder::{self, Partial};

/// Arguments of `record`.
#[derive(Args)]
pub struct RecordArgs {
    /// Scenario: a built-in name (runup, fault_onset, sfd_switching, sfd_on_at_resonance) or a YAML file.
    #[arg(long)]
    pub scenario: String,
    /// Bag folder to create (its missing parents too); it must not exist,
    /// unless --force. Written as `.NAME.partial-HOST-PID` beside it and
    /// renamed when closed.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace the bag folder --out if it exists (only a bag that record
    /// wrote, checked against its manifest, or a folder that holds nothing
    /// but a bag: metadata.yaml and .mcap files).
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

/// The `ros2msg` schema of a topic's type: its definition, then each
/// dependency under `MSG: pkg/Type`, separated as rosbag2 does.
pub fn schema(topic: &Topic) -> Result<String, String> {
    let m = topic.message;
    bag::schema_of(
        m.name,
        m.definition,
        m.dependencies,
        MessageType::own_definition,
    )
    .map_err(|e| format!("topic {}: {e}", topic.name))
}

/// The QoS the node offers on `topic`.
pub fn qos(topic: &Topic) -> OfferedQos {
    match topic.qos {
        TopicQos::Reliable(depth) => OfferedQos::reliable(depth),
        TopicQos::ReliableTransientLocal(depth) => OfferedQos {
            durability: Durability::TransientLocal,
            ..OfferedQos::reliable(depth)
        },
        TopicQos::SensorData => OfferedQos::best_effort(TopicQos::SensorData.depth()),
    }
}

/// The bag being written: an [`Outputs`] sink. A write that fails is kept
/// in `error` (a sink cannot return it) and stops further writes.
struct BagSink {
    bag: BagWriter,
    /// The bag's topic of each of [`Topic::published_by_session`].
    ids: Vec<(&'static Topic, TopicId)>,
    error: Option<RecordError>,
}

impl BagSink {
    /// The bag's topic of `topic` and the log time of `stamp_ns`; `None`
    /// once a write has failed (none follows) or for a topic not in the
    /// bag (kept as the error).
    fn target(&mut self, topic: &Topic, stamp_ns: i64) -> Option<(TopicId, u64)> {
        if self.error.is_some() {
            return None;
        }
        let Some(&(_, id)) = self.ids.iter().find(|(k, _)| *k == topic) else {
            self.error = Some(RecordError::Failed(format!(
                "topic {} is not in the bag",
                topic.name
            )));
            return None;
        };
        Some((id, u64::try_from(stamp_ns).unwrap_or(0)))
    }

    /// Keep the error of a failed write.
    fn keep(&mut self, written: Result<(), BagError>) {
        if let Err(e) = written {
            // A BagError keeps its kind: a full disk stays NoSpace.
            self.error = Some(e.into());
        }
    }

    fn write<T: Serialize>(&mut self, topic: &Topic, stamp_ns: i64, msg: &T) {
        if let Some((id, t)) = self.target(topic, stamp_ns) {
            let written = self.bag.write(id, t, msg);
            self.keep(written);
        }
    }

    fn write_block(&mut self, topic: &Topic, msg: &SampleBlock) {
        if let Some((id, t)) = self.target(topic, msg.header.stamp.to_nanos()) {
            let written = self.bag.write_cdr_with(id, t, |buf| encode_block(msg, buf));
            self.keep(written);
        }
    }
}

/// A block's ROS 2 CDR appended to `cdr`: the encapsulation header, then
/// the payload of the rig's one SampleBlock encoder
/// ([`SampleBlock::write_cdr`], the bytes the node publishes; the samples
/// in one copy).
fn encode_block(msg: &SampleBlock, cdr: &mut Vec<u8>) -> Result<(), bag::CdrLengthError> {
    cdr.reserve(CDR_LE_HEADER.len() + msg.cdr_len_bound());
    cdr.extend_from_slice(&CDR_LE_HEADER);
    msg.write_cdr(cdr)
        .map_err(|e| bag::CdrLengthError { length: e.length })
}

impl Outputs for BagSink {
    fn block(&mut self, topic: &'static Topic, _set: &'static SensorSet, msg: SampleBlock) {
        self.write_block(topic, &msg);
    }
    fn state(&mut self, msg: RigState) {
        self.write(&Topic::STATE, msg.header.stamp.to_nanos(), &msg);
    }
    fn clock(&mut self, msg: Clock) {
        self.write(&Topic::CLOCK, msg.clock.to_nanos(), &msg);
    }
    fn truth(&mut self, msg: RigTruth) {
        self.write(&Topic::TRUTH, msg.header.stamp.to_nanos(), &msg);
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

/// A recording that ran to the end or was stopped by a signal; its bag is
/// closed either way.
#[derive(Debug)]
pub struct Recorded {
    /// What the bag holds.
    pub summary: BagSummary,
    /// Steps run.
    pub steps: u64,
    /// Simulated time (s) at which SIGINT or SIGTERM stopped it, if one did.
    pub interrupted_at_s: Option<f64>,
    /// The ground truth after the last step.
    pub truth: GroundTruth,
}

/// A recording that failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The disk is full: every later bag would fail the same way.
    #[error("{0}")]
    NoSpace(String),
    /// Anything else.
    #[error("{0}")]
    Failed(String),
}

impl From<BagError> for RecordError {
    fn from(e: BagError) -> Self {
        match e {
            BagError::NoSpace { .. } => RecordError::NoSpace(e.to_string()),
            e => RecordError::Failed(e.to_string()),
        }
    }
}

/// The `custom_data` key of `metadata.yaml` that marks a recording a
/// signal stopped (its value: the simulated seconds recorded).
pub const INTERRUPTED_KEY: &str = "rotor_rig.interrupted_at_s";

/// Run `scenario` on rig `setup` through the node's tick and write the
/// node's topics (in namespace `ns`) as bag `name` into the existing
/// folder `dir` (its temporary one, renamed by the caller when complete);
/// `progress` hears the steps done after each tick. SIGINT or SIGTERM (see
/// [`crate::interrupt`]) stops it at the end of a tick with the bag closed
/// properly. Everything in the bag is a function of the rig and the
/// scenario (simulated-time stamps, no wall clock, no host), so the same
/// inputs give the same bytes.
pub fn record_bag(
    setup: &RigSetup,
    scenario: &Scenario,
    dir: &Path,
    name: &str,
    ns: &str,
    progress: impl FnMut(u64),
) -> Result<Recorded, RecordError> {
    let session = RigSession::new(setup, Some(scenario), 0)
        .map_err(|e| RecordError::Failed(e.to_string()))?;
    record_session(session, setup, dir, name, ns, progress, |_| ()).map(|(r, ())| r)
}

/// [`record_bag`] with the session of the rig and the scenario made
/// already (`record` makes it once, to count its steps too); `alongside`
/// runs with the bag's summary while its MCAP file is being synced
/// ([`BagWriter::finish_overlapped_with`]).
fn record_session<T>(
    mut session: RigSession,
    setup: &RigSetup,
    dir: &Path,
    name: &str,
    ns: &str,
    mut progress: impl FnMut(u64),
    alongside: impl FnOnce(&BagSummary) -> T,
) -> Result<(Recorded, T), RecordError> {
    let failed = |e: String| RecordError::Failed(e);
    let options = BagOptions::new(concat!("rotor-rig ", env!("CARGO_PKG_VERSION")));
    let mut bag = BagWriter::create_in(dir, name, &options)?;
    let mut ids = Vec::new();
    for topic in Topic::published_by_session() {
        let schema = schema(topic).map_err(failed)?;
        let id = bag.add_topic(&TopicSpec {
            name: &topic.full_name(ns),
            type_name: topic.type_name(),
            schema: &schema,
            qos: qos(topic),
        })?;
        ids.push((topic, id));
    }
    let mut sink = BagSink {
        bag,
        ids,
        error: None,
    };
    let tick_s = setup.node.tick_period_s;
    let mut done = 0_u64;
    let mut interrupted_at_s = None;
    // The node's tick, as fast as possible: a step loop outside
    // rotor_session only in that it picks the tick lengths (the last one
    // cut to the scenario's end) and reports progress.
    while let Some(left) = session.scenario_remaining_steps().filter(|&n| n > 0) {
        if crate::interrupt::stop_requested() {
            interrupted_at_s = Some(session.sim().time());
            break;
        }
        let steps = session.steps_for(tick_s).min(left).max(1);
        session.tick(steps, &mut sink).map_err(|e| {
            failed(format!(
                "{e} (the node would reset; a recording stops here, at run time {:.6} s)",
                session.sim().time()
            ))
        })?;
        if let Some(e) = sink.error.take() {
            return Err(e);
        }
        done += steps;
        progress(done);
    }
    if let Some(t) = interrupted_at_s {
        sink.bag.set_custom_data(INTERRUPTED_KEY, &format!("{t:?}"));
    }
    // The caller renames the folder into place after this.
    let (summary, beside) = sink.bag.finish_overlapped_with(alongside)?;
    let recorded = Recorded {
        summary,
        steps: done,
        interrupted_at_s,
        truth: GroundTruth::of(session.sim()),
    };
    Ok((recorded, beside))
}

/// What `record` writes: the purpose in its folders' manifests and
/// markers (any `record` may replace, with `--force`, a bag `record` wrote).
const RECORD_PURPOSE: &str = "rotor-rig record";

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
    let ns = checked_namespace(&args.ns).map_err(|e| format!("--ns: {e}"))?;
    let scenario = Scenario::load(&args.scenario).map_err(|e| e.to_string())?;
    let setup = scenario_setup(&scenario, &args.preset, &pairs)?;
    let session = RigSession::new(&setup, Some(&scenario), 0).map_err(|e| e.to_string())?;
    let total = session.scenario_remaining_steps().unwrap_or(0);
    let dir = &args.out;
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && *n != "..")
        .ok_or_else(|| format!("--out {}: needs a folder name", dir.display()))?
        .to_string();
    for note in output_folder::clean_stale(dir, RECORD_PURPOSE)? {
        errln!("rotor-rig: {note}");
    }
    if dir.exists() {
        if !args.force {
            return Err(format!(
                "--out {}: already exists (--force replaces a bag that record wrote)",
                dir.display()
            ));
        }
        if dir.join(output_folder::MANIFEST).exists() {
            output_folder::remove_complete(dir, RECORD_PURPOSE)?;
        } else {
            remove_bag_folder(dir)?;
        }
        if !args.quiet {
            errln!(
                "rotor-rig: --force: removed the existing bag {}",
                dir.display()
            );
        }
    }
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
    crate::interrupt::stop_flag();
    let partial = Partial::begin(dir, RECORD_PURPOSE)?;
    // The manifest is written and synced while the MCAP file syncs: the
    // folder is published (renamed) only once both are on disk.
    let written =
        |summary: &BagSummary| partial.write_manifest(&output_folder::written_entries(summary));
    let recorded = record_session(
        session,
        &setup,
        &partial.dir,
        &name,
        &ns,
        |done| {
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
        },
        written,
    );
    bar.finish_and_clear();
    let (recorded, manifest) = match recorded {
        Ok(r) => r,
        Err(e) => {
            let _ = partial.discard();
            return Err(e.to_string());
        }
    };
    partial.publish(manifest?)?;
    let wall = started.elapsed().as_secs_f64();
    let sim_s = recorded.steps as f64 * dt;
    if let Some(t) = recorded.interrupted_at_s {
        return Err(format!(
            "record: interrupted by a signal at {t:.3} s of {:.3} s simulated: the bag {} holds the run up to there, closed (summary and metadata.yaml, custom_data {INTERRUPTED_KEY})",
            total as f64 * dt,
            dir.display()
        ));
    }
    if !args.quiet {
        errln!("rotor-rig: wrote bag {}", dir.display());
        outln!(
            "record: {} ({}, {sim_s:.3} s simulated in {wall:.3} s wall: {:.1}x real time)",
            dir.display(),
            scenario.source,
            sim_s / wall.max(1e-9)
        )?;
        for t in &recorded.summary.topics {
            outln!("record: {}: {} messages", t.name, t.count)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotor_session::interface::{Header, Time};

    #[test]
    fn a_block_written_by_hand_has_the_bytes_serde_gives() {
        for (frame, names, n) in [
            ("", vec![], 0),
            ("p", vec!["x"], 3),
            ("probes", vec!["lp_x", "y"], 5),
        ] {
            let block = SampleBlock {
                header: Header {
                    stamp: Time {
                        sec: -2,
                        nanosec: 999_999_999,
                    },
                    frame_id: frame.into(),
                },
                sample_rate_hz: 25_600.0,
                channel_names: names.iter().map(|s| s.to_string()).collect(),
                unit: "m/s^2".into(),
                samples_per_channel: n,
                data: (0..n * names.len() as u32)
                    .map(|k| f64::from(k).sin() * 1e-6)
                    .collect(),
            };
            let mut by_hand = Vec::new();
            encode_block(&block, &mut by_hand).expect("small");
            assert_eq!(by_hand, bag::cdr(&block).expect("serializable"), "{frame}");
        }
    }
}
