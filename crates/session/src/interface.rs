//! The messages the rig publishes, as plain serde structs with no ROS
//! dependency: the node wraps them for ros2-client, the recorder
//! (`rotor-rig record`) serializes them to CDR into a rosbag2 bag. A struct
//! lists its .msg fields in order with the matching primitive (float64 →
//! f64, uint32 → u32, string → String, T[] → `Vec<T>`, a nested message → a
//! nested struct), which is what CDR needs.
//!
//! - [`SampleBlock`] `rotor_rig_msgs/msg/SampleBlock` (`msg/msg/SampleBlock.msg`);
//! - [`RigState`] `rotor_rig_msgs/msg/RigState` (`msg/msg/RigState.msg`);
//! - [`Clock`] `rosgraph_msgs/msg/Clock`; [`Header`] `std_msgs/msg/Header`;
//!   [`Time`] `builtin_interfaces/msg/Time`;
//! - the commands the node takes: [`SpeedCommand`], [`SfdEnable`],
//!   [`DefectCommand`]; and [`DiagnosticArray`] (`diagnostic_msgs`).
//!
//! The node's `msgs::layout_tests` check every struct against its .msg.

use rotor_measurement::SensorSet;
use serde::{Deserialize, Serialize};

mod cdr;
pub use cdr::CdrTooLong;

/// builtin_interfaces/msg/Time: seconds and nanoseconds (< 10⁹).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// Time zero.
    pub const ZERO: Time = Time { sec: 0, nanosec: 0 };

    /// From nanoseconds (since the epoch or the start of the run),
    /// saturating at the ends of the `i32` seconds.
    pub fn from_nanos(ns: i64) -> Self {
        let sec = ns.div_euclid(1_000_000_000);
        let nanosec = ns.rem_euclid(1_000_000_000) as u32;
        match i32::try_from(sec) {
            Ok(sec) => Time { sec, nanosec },
            Err(_) if sec < 0 => Time {
                sec: i32::MIN,
                nanosec: 0,
            },
            Err(_) => Time {
                sec: i32::MAX,
                nanosec: 999_999_999,
            },
        }
    }

    /// Nanoseconds.
    pub fn to_nanos(&self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }
}

/// std_msgs/msg/Header
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// Frame.
    pub frame_id: String,
}

/// rotor_rig_msgs/msg/SampleBlock; its CDR is written by hand
/// ([`SampleBlock::write_cdr`], the samples in one copy), for the node's
/// publishers and the recorder's bags alike.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SampleBlock {
    /// Stamp of the first sample; the sensor set's frame.
    pub header: Header,
    /// Hz.
    pub sample_rate_hz: f64,
    /// In data order.
    pub channel_names: Vec<String>,
    /// Shared unit.
    pub unit: String,
    /// Samples per channel.
    pub samples_per_channel: u32,
    /// Channel-major samples.
    pub data: Vec<f64>,
}

/// rotor_rig_msgs/msg/RigState (see `msg/msg/RigState.msg` for each field).
#[allow(missing_docs)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RigState {
    pub header: Header,
    pub sim_time_s: f64,
    pub lp_speed_rad_s: f64,
    pub hp_speed_rad_s: f64,
    pub lp_angle_rad: f64,
    pub hp_angle_rad: f64,
    pub speed_ratio: f64,
    pub target_lp_speed_rad_s: f64,
    pub support_names: Vec<String>,
    pub sfd_enabled: Vec<bool>,
    pub sfd_max_eccentricity: Vec<f64>,
    pub sfd_wall_contacts: u64,
    pub lp_freq_hz: f64,
    pub hp_freq_hz: f64,
    pub real_time_factor: f64,
    pub overruns: u64,
    pub refused_commands: u64,
}

/// rosgraph_msgs/msg/Clock
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// The simulation time.
    pub clock: Time,
}

/// rotor_rig_msgs/msg/SpeedCommand
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SpeedCommand {
    /// rad/s.
    pub target_lp_speed_rad_s: f64,
    /// rad/s².
    pub ramp_rate_rad_s2: f64,
    /// 0 = keep.
    pub speed_ratio: f64,
}

/// rotor_rig_msgs/msg/SfdEnable
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SfdEnable {
    /// One per support, in support order (`RigState::support_names`).
    pub enabled: Vec<bool>,
}

/// rotor_rig_msgs/msg/DefectCommand
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DefectCommand {
    /// Defect present.
    pub present: bool,
    /// m.
    pub depth_m: f64,
    /// m.
    pub length_m: f64,
    /// rad.
    pub initial_angle_rad: f64,
    /// `LOCATION_INNER` 0, `LOCATION_OUTER` 1, `LOCATION_ROLLER` 2.
    pub location: u8,
}

/// diagnostic_msgs/msg/KeyValue
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

impl KeyValue {
    /// A pair from anything printable.
    pub fn new(key: &str, value: impl ToString) -> Self {
        Self {
            key: key.to_string(),
            value: value.to_string(),
        }
    }
}

/// diagnostic_msgs/msg/DiagnosticStatus
#[allow(missing_docs)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// `byte`: OK 0, WARN 1, ERROR 2, STALE 3.
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

#[allow(missing_docs)]
impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
}

/// diagnostic_msgs/msg/DiagnosticArray
#[allow(missing_docs)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}

/// A message type the rig speaks: its ROS 2 name and, for the rig's own
/// types, its `.msg` definition (a bag's schema is built from it and from
/// the standard types it uses).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MessageType {
    /// `package/msg/Type`.
    pub name: &'static str,
    /// The `.msg` text of a `rotor_rig_msgs` type; `None` for a standard
    /// type (its text is ROS 2's).
    pub definition: Option<&'static str>,
    /// The standard types its definition uses, as `package/Type`, each
    /// before the types it uses (rosbag2's schema order).
    pub dependencies: &'static [&'static str],
}

impl MessageType {
    /// `rotor_rig_msgs/msg/SampleBlock`.
    pub const SAMPLE_BLOCK: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/SampleBlock",
        include_str!("../../../msg/msg/SampleBlock.msg"),
    );
    /// `rotor_rig_msgs/msg/RigState`.
    pub const RIG_STATE: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/RigState",
        include_str!("../../../msg/msg/RigState.msg"),
    );
    /// `rotor_rig_msgs/msg/SpeedCommand`.
    pub const SPEED_COMMAND: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/SpeedCommand",
        include_str!("../../../msg/msg/SpeedCommand.msg"),
    );
    /// `rotor_rig_msgs/msg/SfdEnable`.
    pub const SFD_ENABLE: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/SfdEnable",
        include_str!("../../../msg/msg/SfdEnable.msg"),
    );
    /// `rotor_rig_msgs/msg/DefectCommand`.
    pub const DEFECT_COMMAND: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/DefectCommand",
        include_str!("../../../msg/msg/DefectCommand.msg"),
    );
    /// `rotor_rig_msgs/msg/RigTruth` (its defects are `DefectTruth`s).
    pub const RIG_TRUTH: MessageType = MessageType {
        name: "rotor_rig_msgs/msg/RigTruth",
        definition: Some(include_str!("../../../msg/msg/RigTruth.msg")),
        dependencies: &[
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "rotor_rig_msgs/DefectTruth",
        ],
    };
    /// `rotor_rig_msgs/msg/FaultReport`.
    pub const FAULT_REPORT: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/FaultReport",
        include_str!("../../../msg/msg/FaultReport.msg"),
    );
    /// `rotor_rig_msgs/msg/Score`.
    pub const SCORE: MessageType = MessageType::own(
        "rotor_rig_msgs/msg/Score",
        include_str!("../../../msg/msg/Score.msg"),
    );
    /// `rosgraph_msgs/msg/Clock`.
    pub const CLOCK: MessageType = MessageType {
        name: "rosgraph_msgs/msg/Clock",
        definition: None,
        dependencies: &["builtin_interfaces/Time"],
    };
    /// `diagnostic_msgs/msg/DiagnosticArray`.
    pub const DIAGNOSTIC_ARRAY: MessageType = MessageType {
        name: "diagnostic_msgs/msg/DiagnosticArray",
        definition: None,
        dependencies: &[
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "diagnostic_msgs/DiagnosticStatus",
            "diagnostic_msgs/KeyValue",
        ],
    };

    /// A `rotor_rig_msgs` type with its definition; every one of them
    /// carries (at most) a `std_msgs/Header`.
    const fn own(name: &'static str, definition: &'static str) -> Self {
        MessageType {
            name,
            definition: Some(definition),
            dependencies: &["std_msgs/Header", "builtin_interfaces/Time"],
        }
    }

    /// The `.msg` text of a `rotor_rig_msgs` type used inside another, by
    /// `package/Type` (what a schema lists under `MSG:`).
    pub fn own_definition(name: &str) -> Option<&'static str> {
        match name {
            "rotor_rig_msgs/DefectTruth" => Some(include_str!("../../../msg/msg/DefectTruth.msg")),
            _ => None,
        }
    }

    /// The package (`rotor_rig_msgs`).
    pub fn package(&self) -> &'static str {
        self.name.split('/').next().unwrap_or(self.name)
    }

    /// The type's own name (`SampleBlock`).
    pub fn short_name(&self) -> &'static str {
        self.name.rsplit('/').next().unwrap_or(self.name)
    }
}

/// The history of a sensor-data publisher: a second of blocks at the
/// default block size (512 samples at 25.6 kHz). RustDDS sends from a
/// thread of its own, and keep-last drops the oldest sample even when that
/// thread has not sent it yet: with 10 (200 ms), 32 rigs started at once on
/// 2 cores lost blocks in each of 3 runs (4 to 38 dropped unsent) while
/// they discovered each other; with 50, in none of 3
/// (`benches/fleet.py`, README "Speed"). A sent block stays in the history
/// until 50 newer ones push it out: the three sets' 50 blocks take 3.7 MB
/// of a node while they have readers.
pub const SENSOR_DATA_DEPTH: u32 = 50;

/// The quality of service of a topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TopicQos {
    /// Best effort, volatile (ROS 2's sensor data profile), keep last
    /// [`SENSOR_DATA_DEPTH`].
    SensorData,
    /// Reliable, keep last N, volatile.
    Reliable(u32),
    /// Reliable, keep last N, transient local: a subscriber that joins late
    /// gets the last N at once. Volatile subscribers match it too; a
    /// transient-local subscriber matches no volatile publisher.
    ReliableTransientLocal(u32),
}

impl TopicQos {
    /// History depth (keep last N).
    pub const fn depth(self) -> u32 {
        match self {
            TopicQos::SensorData => SENSOR_DATA_DEPTH,
            TopicQos::Reliable(n) | TopicQos::ReliableTransientLocal(n) => n,
        }
    }
}

/// Who writes a topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TopicRole {
    /// Published by the session ([`crate::session::Outputs`]): the node
    /// publishes it over DDS, `rotor-rig record` writes it into every bag.
    Session,
    /// Published by the node alone (its own health).
    Node,
    /// Subscribed by the node: a command.
    Command,
}

/// One row of the topic table [`Topic::ALL`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Topic {
    /// The name (relative names resolve in the node's namespace).
    pub name: &'static str,
    /// The message type.
    pub message: MessageType,
    /// The QoS.
    pub qos: TopicQos,
    /// Who writes it.
    pub role: TopicRole,
    /// The sensor set whose sample blocks it carries, if any.
    pub set: Option<&'static SensorSet>,
}

impl Topic {
    /// `state`: the rig's state and ground truth.
    pub const STATE: Topic =
        Topic::session("state", MessageType::RIG_STATE, TopicQos::Reliable(10));
    /// `/clock`: simulated time (the node publishes it only off the wall
    /// clock).
    pub const CLOCK: Topic = Topic::session("/clock", MessageType::CLOCK, TopicQos::Reliable(1));
    /// `truth`: what a real rig would not tell a detector (the ground
    /// truth, [`crate::diagnosis`]), at each state instant.
    pub const TRUTH: Topic = Topic::session(
        "truth",
        MessageType::RIG_TRUTH,
        TopicQos::ReliableTransientLocal(10),
    );
    /// `score`: the live score of the fault reports (the node's own).
    pub const SCORE: Topic = Topic {
        name: "score",
        message: MessageType::SCORE,
        qos: TopicQos::Reliable(10),
        role: TopicRole::Node,
        set: None,
    };
    /// `/diagnostics`: the node's health.
    pub const DIAGNOSTICS: Topic = Topic {
        name: "/diagnostics",
        message: MessageType::DIAGNOSTIC_ARRAY,
        qos: TopicQos::Reliable(10),
        role: TopicRole::Node,
        set: None,
    };
    /// `speed_command`: a speed target and ramp.
    pub const SPEED_COMMAND: Topic = Topic::command("speed_command", MessageType::SPEED_COMMAND);
    /// `sfd_enable`: the damper switches.
    pub const SFD_ENABLE: Topic = Topic::command("sfd_enable", MessageType::SFD_ENABLE);
    /// `defect_command`: the defect.
    pub const DEFECT_COMMAND: Topic = Topic::command("defect_command", MessageType::DEFECT_COMMAND);
    /// `fault_reports`: diagnosis nodes' verdicts, scored (never a
    /// command to the rig); deep, as detectors publish in bursts.
    pub const FAULT_REPORTS: Topic = Topic {
        name: "fault_reports",
        message: MessageType::FAULT_REPORT,
        qos: TopicQos::Reliable(100),
        role: TopicRole::Command,
        set: None,
    };

    /// The topics that carry no sensor set, in table order after the
    /// sets'.
    const OTHERS: [Topic; 9] = [
        Topic::STATE,
        Topic::CLOCK,
        Topic::TRUTH,
        Topic::SCORE,
        Topic::DIAGNOSTICS,
        Topic::SPEED_COMMAND,
        Topic::SFD_ENABLE,
        Topic::DEFECT_COMMAND,
        Topic::FAULT_REPORTS,
    ];

    /// The topic table: every topic the node publishes or subscribes and
    /// `rotor-rig record` writes (its [`TopicRole::Session`] rows), in this
    /// order: one row per sensor set of [`SensorSet::ALL`] (its name, its
    /// blocks as `SampleBlock`s, sensor-data QoS), then `OTHERS`.
    /// The node's endpoints, the recorder's bag topics and the docs' table
    /// derive from it.
    pub const ALL: [Topic; SensorSet::ALL.len() + Self::OTHERS.len()] = {
        let mut all = [Topic::STATE; SensorSet::ALL.len() + Self::OTHERS.len()];
        let mut i = 0;
        while i < SensorSet::ALL.len() {
            all[i] = Topic::blocks(SensorSet::ALL[i]);
            i += 1;
        }
        while i < all.len() {
            all[i] = Self::OTHERS[i - SensorSet::ALL.len()];
            i += 1;
        }
        all
    };

    /// The row of sensor set `set`'s blocks: its name, sensor-data QoS.
    const fn blocks(set: &'static SensorSet) -> Self {
        Topic {
            name: set.name,
            message: MessageType::SAMPLE_BLOCK,
            qos: TopicQos::SensorData,
            role: TopicRole::Session,
            set: Some(set),
        }
    }

    const fn session(name: &'static str, message: MessageType, qos: TopicQos) -> Self {
        Topic {
            name,
            message,
            qos,
            role: TopicRole::Session,
            set: None,
        }
    }

    const fn command(name: &'static str, message: MessageType) -> Self {
        Topic {
            name,
            message,
            qos: TopicQos::Reliable(10),
            role: TopicRole::Command,
            set: None,
        }
    }

    /// The session's topics (what a bag holds), in table order.
    pub fn published_by_session() -> impl Iterator<Item = &'static Topic> {
        Self::ALL.iter().filter(|t| t.role == TopicRole::Session)
    }

    /// The topic of sensor set `set`'s blocks (the table's row
    /// [`SensorSet::index`]: [`Self::ALL`] begins with one row per set).
    pub fn of_set(set: &SensorSet) -> &'static Topic {
        &Self::ALL[set.index()]
    }

    /// The ROS 2 type name.
    pub fn type_name(&self) -> &'static str {
        self.message.name
    }

    /// The full name in namespace `ns` (`/clock` stays `/clock`).
    pub fn full_name(&self, ns: &str) -> String {
        if self.name.starts_with('/') {
            self.name.to_string()
        } else {
            format!("{}/{}", ns.trim_end_matches('/'), self.name)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_sensor_set_has_one_topic_and_names_are_unique() {
        for q in SensorSet::ALL {
            let rows: Vec<&Topic> = Topic::ALL.iter().filter(|t| t.set == Some(q)).collect();
            assert_eq!(rows.len(), 1, "{q:?}");
            assert_eq!(Topic::of_set(q), rows[0]);
            assert_eq!(rows[0].name, q.name);
        }
        for (i, a) in Topic::ALL.iter().enumerate() {
            for b in &Topic::ALL[i + 1..] {
                assert_ne!(a.name, b.name);
            }
        }
    }

    /// docs/ROS.md prints the table: a row per topic, with its type and QoS.
    #[test]
    fn the_docs_print_the_table() {
        let doc = include_str!("../../../docs/ROS.md");
        for t in Topic::ALL {
            let name = match t.role {
                TopicRole::Command => format!("`{}` (sub)", t.name),
                _ => format!("`{}`", t.name),
            };
            let qos = match t.qos {
                TopicQos::SensorData => {
                    format!("best effort, keep last {SENSOR_DATA_DEPTH}, volatile")
                }
                TopicQos::Reliable(n) => format!("reliable, keep last {n}"),
                TopicQos::ReliableTransientLocal(n) => {
                    format!("reliable, keep last {n}, transient local")
                }
            };
            let row = format!("| {name} | `{}` | {qos} |", t.type_name());
            assert!(doc.contains(&row), "docs/ROS.md lacks the row {row}");
        }
    }

    #[test]
    fn type_names_split_into_package_and_type() {
        assert_eq!(MessageType::SAMPLE_BLOCK.package(), "rotor_rig_msgs");
        assert_eq!(MessageType::SAMPLE_BLOCK.short_name(), "SampleBlock");
        assert_eq!(Topic::CLOCK.full_name("/rig/"), "/clock");
        assert_eq!(Topic::STATE.full_name("/rig"), "/rig/state");
    }
}
