//! # ros2_glue: what every ROS 2 node in Rust needs beside ros2-client
//!
//! Generic, with nothing of the rig in it: the rig's node and tool use it,
//! and so could any other node.
//!
//! - [`ros_args`] — `--ros-args … [--]` parsed as rcl does it (ros2-client
//!   does not);
//! - [`ros_env`] — a `Context` that honours `ROS_DOMAIN_ID`,
//!   `ROS_AUTOMATIC_DISCOVERY_RANGE` and `ROS_LOCALHOST_ONLY` (RustDDS reads
//!   none of them);
//! - [`params_file`] — params files and `-p` overrides, flattened to dotted
//!   names;
//! - [`parameters`] — parameters with descriptors (description, read-only,
//!   ranges) and the six `rcl_interfaces` parameter services;
//! - [`qos`] — QoS presets that match rclpy's usual profiles;
//! - [`endpoints`] — publishers and subscriptions under remapped names;
//!   [`serialized`] — a publisher of CDR the caller wrote itself;
//! - [`inbox`] — command subscriptions that an unreadable message cannot
//!   block;
//! - [`logging`] — console and `/rosout` logging with the caller's file and
//!   line;
//! - [`pacing`] — tick timer, overruns, real-time factor, time bases;
//! - [`layout`] — a serde struct checked against its `.msg` file;
//! - [`console`] — stdout that a closed pipe or a full device cannot make
//!   panic;
//! - [`bag`] — a rosbag2 MCAP writer (CDR messages, ros2msg schemas,
//!   `metadata.yaml`); [`bag_read`] — its reader (topics, QoS, messages
//!   as recorded, CDR decoding); [`replay`] — a bag put back on the graph
//!   under its recorded names and QoS, paced, with `/clock`;
//! - [`foxglove`] — a Foxglove WebSocket endpoint beside the DDS one (the
//!   same CDR, `ros2msg` schemas, client publishing, parameters).
//!
//! May import no crate of the rig.
#![warn(missing_docs)]

pub mod bag;
pub mod bag_read;
pub mod console;
pub mod endpoints;
pub mod foxglove;
pub mod inbox;
pub mod layout;
pub mod logging;
pub mod pacing;
pub mod parameters;
pub mod params_file;
pub mod qos;
pub mod replay;
pub mod ros_args;
pub mod ros_env;
pub mod serialized;
