//! The messages the rig publishes, as plain serde structs with no ROS
//! dependency: the node wraps them for ros2-client, the recorder
//! (`rotor-rig record`) serializes them to CDR into a rosbag2 bag. A struct
//! lists its .msg fields in order with the matching primitive (float64 →
//! f64, uint32 → u32, string → String, T[] → Vec<T>, a nested message → a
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

use serde::{Deserialize, Serialize};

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

/// rotor_rig_msgs/msg/SampleBlock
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
    pub sfd_lp_front: bool,
    pub sfd_lp_rear: bool,
    pub sfd_hp_front: bool,
    pub sfd_lp_front_max_eccentricity: f64,
    pub sfd_lp_rear_max_eccentricity: f64,
    pub sfd_hp_front_max_eccentricity: f64,
    pub sfd_wall_contacts: u64,
    pub defect_present: bool,
    pub defect_depth_m: f64,
    pub defect_length_m: f64,
    pub defect_span_rad: f64,
    pub defect_angle_rad: f64,
    pub cage_freq_hz: f64,
    pub lp_freq_hz: f64,
    pub hp_freq_hz: f64,
    pub inner_defect_freq_hz: f64,
    pub outer_defect_freq_hz: f64,
    pub roller_pass_freq_hz: f64,
    pub defect_location: u8,
    pub defect_count: u32,
    pub defect_onset_s: f64,
    pub defect_freq_hz: f64,
    pub roller_spin_freq_hz: f64,
    pub roller_defect_freq_hz: f64,
    pub cage_angle_rad: f64,
    pub cage_slip: f64,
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
    /// Support 1.
    pub lp_front: bool,
    /// Support 2.
    pub lp_rear: bool,
    /// Support 3.
    pub hp_front: bool,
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

/// The published topics of the rig's data (relative names resolve in the
/// node's namespace), with their types and QoS.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topic {
    /// `displacement`, SampleBlock, best effort.
    Displacement,
    /// `acceleration`, SampleBlock, best effort.
    Acceleration,
    /// `state`, RigState, reliable.
    State,
    /// `/clock`, Clock, reliable keep last 1.
    Clock,
    /// `truth`, RigTruth, reliable: what a real rig would not tell a
    /// detector (the ground truth, [`crate::diagnosis`]).
    Truth,
}

impl Topic {
    /// Every topic, in this order.
    pub const ALL: [Topic; 5] = [
        Topic::Displacement,
        Topic::Acceleration,
        Topic::State,
        Topic::Clock,
        Topic::Truth,
    ];

    /// The name (relative, except `/clock`).
    pub fn name(self) -> &'static str {
        match self {
            Topic::Displacement => "displacement",
            Topic::Acceleration => "acceleration",
            Topic::State => "state",
            Topic::Clock => "/clock",
            Topic::Truth => "truth",
        }
    }

    /// The ROS 2 type name.
    pub fn type_name(self) -> &'static str {
        match self {
            Topic::Displacement | Topic::Acceleration => "rotor_rig_msgs/msg/SampleBlock",
            Topic::State => "rotor_rig_msgs/msg/RigState",
            Topic::Clock => "rosgraph_msgs/msg/Clock",
            Topic::Truth => "rotor_rig_msgs/msg/RigTruth",
        }
    }

    /// Whether the QoS is reliable (else best effort).
    pub fn reliable(self) -> bool {
        matches!(self, Topic::State | Topic::Clock | Topic::Truth)
    }

    /// History depth (keep last N).
    pub fn depth(self) -> u32 {
        match self {
            Topic::Clock => 1,
            _ => 10,
        }
    }
}
