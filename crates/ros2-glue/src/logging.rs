//! Log lines to the console (stderr) and to /rosout, filtered by the
//! `--log-level` severity, as an rclcpp node does.
//!
//! Every `/rosout` record names the file and line of the code that logged
//! (through `#[track_caller]`), not of this module, so that `rqt_console`
//! and `ros2 topic echo /rosout` point at the place that matters.

use std::panic::Location;
use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;
use ros2_client::ros2::LogLevel;
use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};

use crate::ros_args::Severity;

/// A node's logger: console always (unless disabled), /rosout once
/// [attached](Logger::attach).
pub struct Logger {
    handle: Option<NodeLoggingHandle>,
    name: String,
    min: Severity,
    stdout: bool,
}

impl Logger {
    /// A console-only logger for node `name` (before the node exists),
    /// dropping lines below `min`; `stdout` false silences the console.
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

    /// Whether a line at `sev` would be written anywhere (to skip
    /// formatting costly messages).
    pub fn enabled(&self, sev: Severity) -> bool {
        sev >= self.min
    }

    /// Log `msg` at `sev`, stamped with the caller's file and line.
    #[track_caller]
    pub fn log(&self, sev: Severity, msg: &str) {
        self.log_at(sev, msg, Location::caller());
    }

    fn log_at(&self, sev: Severity, msg: &str, at: &Location<'_>) {
        if !self.enabled(sev) {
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
            // A closed stderr must not end the node; /rosout still has it.
            crate::console::eprint_line(format_args!("[{tag}] [{}]: {msg}", self.name));
        }
        if let Some(h) = &self.handle {
            // Rust has no caller function name at run time; rcl's field
            // stays empty rather than naming this module.
            h.rosout_raw(
                Time::now(),
                level,
                &self.name,
                msg,
                at.file(),
                "",
                at.line(),
            );
        }
    }

    /// Debug.
    #[track_caller]
    pub fn debug(&self, msg: &str) {
        self.log_at(Severity::Debug, msg, Location::caller())
    }

    /// Info.
    #[track_caller]
    pub fn info(&self, msg: &str) {
        self.log_at(Severity::Info, msg, Location::caller())
    }

    /// Warning.
    #[track_caller]
    pub fn warn(&self, msg: &str) {
        self.log_at(Severity::Warn, msg, Location::caller())
    }

    /// Error.
    #[track_caller]
    pub fn error(&self, msg: &str) {
        self.log_at(Severity::Error, msg, Location::caller())
    }

    /// Log `msg` at `sev` unless `limit` has let a line through within its
    /// period; the lines held back are counted and the next line that goes
    /// through says how many (a flood of peers must not flood the log).
    #[track_caller]
    pub fn throttled(&self, limit: &mut LogLimit, sev: Severity, msg: &str) {
        let at = Location::caller();
        if let Some(held) = limit.admit() {
            if held == 0 {
                self.log_at(sev, msg, at);
            } else {
                self.log_at(sev, &format!("{msg} ({held} similar lines held back)"), at);
            }
        }
    }
}

/// At most one log line per period ([`Logger::throttled`]).
#[derive(Debug, Clone)]
pub struct LogLimit {
    period: Duration,
    last: Option<Instant>,
    held: u64,
}

impl LogLimit {
    /// One line per `period`.
    pub fn new(period: Duration) -> Self {
        Self {
            period,
            last: None,
            held: 0,
        }
    }

    /// `Some(lines held back since the last one)` when a line may go now.
    pub fn admit(&mut self) -> Option<u64> {
        let now = Instant::now();
        if self
            .last
            .is_some_and(|t| now.saturating_duration_since(t) < self.period)
        {
            self.held += 1;
            return None;
        }
        self.last = Some(now);
        Some(std::mem::take(&mut self.held))
    }

    /// Lines held back so far (since the last one let through).
    pub fn held(&self) -> u64 {
        self.held
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_limit_lets_one_line_per_period_and_counts_the_rest() {
        let mut l = LogLimit::new(Duration::from_secs(3600));
        assert_eq!(l.admit(), Some(0));
        assert_eq!(l.admit(), None);
        assert_eq!(l.admit(), None);
        assert_eq!(l.held(), 2);
        let mut free = LogLimit::new(Duration::ZERO);
        assert_eq!(free.admit(), Some(0));
        assert_eq!(free.admit(), Some(0));
    }

    #[test]
    fn the_caller_is_located() {
        #[track_caller]
        fn where_am_i() -> u32 {
            Location::caller().line()
        }
        let line = line!() + 1;
        let got = where_am_i();
        assert_eq!(got, line);
    }
}
