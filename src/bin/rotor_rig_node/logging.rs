//! Log lines to the console (stderr) and to /rosout, filtered by the
//! `--log-level` severity, as an rclcpp node does.

use ros2_client::builtin_interfaces::Time;
use ros2_client::ros2::LogLevel;
use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};

use crate::ros_args::Severity;

/// The node's logger.
pub struct Logger {
    handle: Option<NodeLoggingHandle>,
    name: String,
    min: Severity,
    stdout: bool,
}

impl Logger {
    /// A console-only logger (before the node exists).
    pub fn console(name: &str, min: Severity, stdout: bool) -> Self {
        Self {
            handle: None,
            name: name.to_string(),
            min,
            stdout,
        }
    }

    /// Also publish on /rosout through `handle`.
    pub fn attach(&mut self, handle: NodeLoggingHandle) {
        self.handle = Some(handle);
    }

    /// Log `msg` at `sev`.
    pub fn log(&self, sev: Severity, msg: &str) {
        if sev < self.min {
            return;
        }
        let (tag, level) = match sev {
            Severity::Debug => ("DEBUG", LogLevel::Debug),
            Severity::Info => ("INFO", LogLevel::Info),
            Severity::Warn => ("WARN", LogLevel::Warn),
            Severity::Error => ("ERROR", LogLevel::Error),
            Severity::Fatal => ("FATAL", LogLevel::Fatal),
        };
        if self.stdout {
            eprintln!("[{tag}] [{}]: {msg}", self.name);
        }
        if let Some(h) = &self.handle {
            h.rosout_raw(
                Time::now(),
                level,
                &self.name,
                msg,
                file!(),
                "rotor_rig_node",
                line!(),
            );
        }
    }

    /// Info.
    pub fn info(&self, msg: &str) {
        self.log(Severity::Info, msg)
    }

    /// Warning.
    pub fn warn(&self, msg: &str) {
        self.log(Severity::Warn, msg)
    }

    /// Error.
    pub fn error(&self, msg: &str) {
        self.log(Severity::Error, msg)
    }
}
