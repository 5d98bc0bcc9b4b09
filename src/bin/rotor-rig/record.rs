//! `rotor-rig record --scenario FILE --out DIR`: run a scenario as fast as
//! possible through the node's own tick ([`rotor_rig::session::RigSession`])
//! and write what the node would publish into a rosbag2 bag (MCAP storage,
//! `DIR/DIR_0.mcap` + `DIR/metadata.yaml`), without DDS.
//!
//! Each message is serialized as ROS 2 CDR (little endian, encapsulation
//! header 00 01 00 00); stamps and log times are simulated time (ns), as the
//! node stamps when it is not paced to the wall clock. The ticks are the
//! node's: `node.tick_period_s` of simulated time each, /clock at the end of
//! each tick.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rotor_rig::acquisition::Quantity;
use rotor_rig::interface::{Clock, RigState, SampleBlock, Topic};
use rotor_rig::scenario::Scenario;
use rotor_rig::session::{Outputs, RigSession};
use serde::Serialize;

/// Arguments of `record`.
#[derive(Args)]
pub struct RecordArgs {
    /// Scenario: a built-in name (runup, fault_onset, sfd_switching) or a YAML file.
    #[arg(long)]
    pub scenario: String,
    /// Bag folder to create (must not exist).
    #[arg(long)]
    pub out: PathBuf,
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

const HEADER_MSG: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const TIME_MSG: &str = "int32 sec\nuint32 nanosec\n";
const CLOCK_MSG: &str = "builtin_interfaces/Time clock\n";
const SAMPLE_BLOCK_MSG: &str = include_str!("../../../msg/msg/SampleBlock.msg");
const RIG_STATE_MSG: &str = include_str!("../../../msg/msg/RigState.msg");
const SEPARATOR: &str =
    "================================================================================\n";

/// A .msg text without comments and blank lines (as rosbags stores it).
fn strip(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let l = line.split('#').next().unwrap_or("").trim();
        if !l.is_empty() {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

/// The `ros2msg` schema of a topic's type: its definition, then each
/// dependency under `MSG: pkg/Type`, separated as rosbag2 does.
pub fn schema(topic: Topic) -> String {
    let main = match topic {
        Topic::Displacement | Topic::Acceleration => SAMPLE_BLOCK_MSG,
        Topic::State => RIG_STATE_MSG,
        Topic::Clock => CLOCK_MSG,
    };
    let mut s = strip(main);
    let deps: &[(&str, &str)] = match topic {
        Topic::Clock => &[("builtin_interfaces/Time", TIME_MSG)],
        _ => &[
            ("std_msgs/Header", HEADER_MSG),
            ("builtin_interfaces/Time", TIME_MSG),
        ],
    };
    for (name, text) in deps {
        s.push_str(SEPARATOR);
        s.push_str(&format!("MSG: {name}\n"));
        s.push_str(text);
    }
    s
}

/// The QoS the node offers on `topic`, as rosbag2 writes it (YAML list).
pub fn qos_yaml(topic: Topic, indent: &str) -> String {
    let never = "nsec: 854775807\n{i}    sec: 9223372036";
    let never = never.replace("{i}", indent);
    format!(
        "{i}- avoid_ros_namespace_conventions: false\n\
         {i}  deadline:\n{i}    {never}\n\
         {i}  depth: {depth}\n\
         {i}  durability: volatile\n\
         {i}  history: keep_last\n\
         {i}  lifespan:\n{i}    {never}\n\
         {i}  liveliness: automatic\n\
         {i}  liveliness_lease_duration:\n{i}    {never}\n\
         {i}  reliability: {rel}",
        i = indent,
        depth = topic.depth(),
        rel = if topic.reliable() {
            "reliable"
        } else {
            "best_effort"
        },
    )
}

/// ROS 2 CDR: the encapsulation header (CDR little endian) and the payload.
pub fn cdr<T: Serialize>(msg: &T) -> Result<Vec<u8>, String> {
    let mut buf = vec![0x00, 0x01, 0x00, 0x00];
    cdr_encoding::to_writer::<T, byteorder::LittleEndian, _>(&mut buf, msg)
        .map_err(|e| format!("CDR serialization: {e}"))?;
    Ok(buf)
}

struct TopicStats {
    full_name: String,
    channel: u16,
    count: u64,
}

/// The bag being written: an [`Outputs`] sink.
struct BagSink {
    writer: mcap::Writer<BufWriter<File>>,
    topics: Vec<(Topic, TopicStats)>,
    first: Option<u64>,
    last: u64,
    error: Option<String>,
}

impl BagSink {
    fn write<T: Serialize>(&mut self, topic: Topic, stamp_ns: i64, msg: &T) {
        if self.error.is_some() {
            return;
        }
        let t = u64::try_from(stamp_ns).unwrap_or(0);
        let result = cdr(msg).and_then(|data| {
            let stats = &mut self
                .topics
                .iter_mut()
                .find(|(k, _)| *k == topic)
                .expect("every topic has a channel")
                .1;
            let header = mcap::records::MessageHeader {
                channel_id: stats.channel,
                sequence: stats.count as u32,
                log_time: t,
                publish_time: t,
            };
            stats.count += 1;
            self.writer
                .write_to_known_channel(&header, &data)
                .map_err(|e| format!("writing the MCAP file: {e}"))
        });
        match result {
            Ok(()) => {
                self.first = Some(self.first.map_or(t, |f| f.min(t)));
                self.last = self.last.max(t);
            }
            Err(e) => self.error = Some(e),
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
}

fn full_name(ns: &str, topic: Topic) -> String {
    let name = topic.name();
    if name.starts_with('/') {
        name.to_string()
    } else {
        format!("{}/{name}", ns.trim_end_matches('/'))
    }
}

fn metadata_yaml(file: &str, sink: &BagSink) -> String {
    let start = sink.first.unwrap_or(0);
    let duration = sink.last.saturating_sub(start);
    let total: u64 = sink.topics.iter().map(|(_, s)| s.count).sum();
    let mut y = String::from("rosbag2_bagfile_information:\n");
    y += "  compression_format: ''\n  compression_mode: ''\n  custom_data: {}\n";
    y += &format!("  duration:\n    nanoseconds: {duration}\n");
    y += &format!(
        "  files:\n  - duration:\n      nanoseconds: {duration}\n    message_count: {total}\n    \
         path: {file}\n    starting_time:\n      nanoseconds_since_epoch: {start}\n"
    );
    y += &format!("  message_count: {total}\n");
    y += &format!("  relative_file_paths:\n  - {file}\n  ros_distro: jazzy\n");
    y += &format!("  starting_time:\n    nanoseconds_since_epoch: {start}\n");
    y += "  storage_identifier: mcap\n  topics_with_message_count:\n";
    for (topic, s) in &sink.topics {
        y += &format!(
            "  - message_count: {}\n    topic_metadata:\n      name: {}\n      \
             offered_qos_profiles:\n{}\n      serialization_format: cdr\n      type: {}\n      \
             type_description_hash: ''\n",
            s.count,
            s.full_name,
            qos_yaml(*topic, "      "),
            topic.type_name()
        );
    }
    y += "  version: 9\n";
    y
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
    let config = scenario
        .rig_config(&args.preset, &pairs)
        .map_err(|e| e.to_string())?;
    let mut session = RigSession::new(&config, Some(&scenario), 0).map_err(|e| e.to_string())?;

    let dir = &args.out;
    if dir.exists() {
        return Err(format!("--out {}: already exists", dir.display()));
    }
    let stem = dir
        .file_name()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .ok_or_else(|| format!("--out {}: needs a folder name", dir.display()))?
        .to_string();
    std::fs::create_dir_all(dir).map_err(|e| format!("--out {}: {e}", dir.display()))?;
    let file_name = format!("{stem}_0.mcap");
    let path = dir.join(&file_name);
    let file = File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("ros2")
        .library(concat!("rotor-rig ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::with_capacity(1 << 20, file))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let mut topics = Vec::new();
    for topic in Topic::ALL {
        let mcap_err = |e: mcap::McapError| format!("{}: {e}", path.display());
        let schema_id = writer
            .add_schema(topic.type_name(), "ros2msg", schema(topic).as_bytes())
            .map_err(mcap_err)?;
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_string(), qos_yaml(topic, ""));
        let full = full_name(&args.ns, topic);
        let channel = writer
            .add_channel(schema_id, &full, "cdr", &meta)
            .map_err(mcap_err)?;
        topics.push((
            topic,
            TopicStats {
                full_name: full,
                channel,
                count: 0,
            },
        ));
    }
    let mut sink = BagSink {
        writer,
        topics,
        first: None,
        last: 0,
        error: None,
    };

    let total = session.scenario_remaining_steps().unwrap_or(0);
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
    let tick_s = config.node.tick_period_s;
    let dt = config.solver.time_step;
    let started = Instant::now();
    let mut done = 0_u64;
    while let Some(left) = session.scenario_remaining_steps().filter(|&n| n > 0) {
        let steps = session.steps_for(tick_s).min(left).max(1);
        session.tick(steps, &mut sink).map_err(|e| {
            format!(
                "{e} (the node would reset; a recording stops here, at run time {:.6} s)",
                session.sim.time()
            )
        })?;
        if let Some(e) = sink.error.take() {
            return Err(e);
        }
        done += steps;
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
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    sink.writer
        .finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let meta = metadata_yaml(&file_name, &sink);
    let meta_path = dir.join("metadata.yaml");
    let mut f = File::create(&meta_path).map_err(|e| format!("{}: {e}", meta_path.display()))?;
    f.write_all(meta.as_bytes())
        .map_err(|e| format!("{}: {e}", meta_path.display()))?;
    let sim_s = done as f64 * dt;
    if !args.quiet {
        println!(
            "record: {} ({}, {sim_s:.3} s simulated in {wall:.3} s wall: {:.1}x real time)",
            dir.display(),
            scenario.source,
            sim_s / wall.max(1e-9)
        );
        for (_, s) in &sink.topics {
            println!("record: {}: {} messages", s.full_name, s.count);
        }
    }
    Ok(())
}
