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
    /// A Foxglove endpoint's `/rosout` channel (its tap and index).
    bridge: Option<(crate::foxglove::Tap, usize)>,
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
            bridge: None,
            name: name.to_string(),
            min,
            stdout,
        }
    }

    /// Also publish on /rosout through `handle`.
    pub fn attach(&mut self, handle: NodeLoggingHandle) {
        self.handle = Some(handle);
    }

    /// Also publish on a Foxglove endpoint's `/rosout` channel `channel`.
    pub fn attach_bridge(&mut self, tap: crate::foxglove::Tap, channel: usize) {
        self.bridge = Some((tap, channel));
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
        if let Some((tap, channel)) = &self.bridge {
            if tap.wants(*channel) {
                let now = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .unwrap_or_default();
                tap.publish(
                    *channel,
                    &crate::foxglove::LogRecord {
                        stamp: (
                            i32::try_from(now.as_secs()).unwrap_or(i32::MAX),
                            now.subsec_nanos(),
                        ),
                        level: level as u8,
                        name: self.name.clone(),
                        msg: msg.to_string(),
                        file: at.file().to_string(),
                        function: String::new(),
                        line: at.line(),
                    },
                );
            }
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

    /// Log `msg` at `sev` unless `limit` has used up its lines for now;
    /// the lines held back are counted and the next line that goes through
    /// says how many (a flood of peers must not flood the log).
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

    /// When `limit` holds lines back and would let one through now, say
    /// how many, as `what: N similar lines held back` (so that the count of
    /// a flood that stopped is not lost).
    #[track_caller]
    pub fn flush_held(&self, limit: &mut LogLimit, sev: Severity, what: &str) {
        if limit.held() == 0 || !limit.ready() {
            return;
        }
        if let Some(held) = limit.admit() {
            let line = format!("{what}: {held} similar lines held back");
            self.log_at(sev, &line, Location::caller());
        }
    }
}

/// A token bucket of log lines ([`Logger::throttled`]): up to `burst` at
/// once, then one per period.
#[derive(Debug, Clone)]
pub struct LogLimit {
    period: Duration,
    burst: f64,
    tokens: f64,
    last: Option<Instant>,
    held: u64,
}

impl LogLimit {
    /// One line per `period`.
    pub fn new(period: Duration) -> Self {
        Self::with_burst(1, period)
    }

    /// `burst` lines at once (at least one), then one per `period`.
    pub fn with_burst(burst: u32, period: Duration) -> Self {
        let burst = f64::from(burst.max(1));
        Self {
            period,
            burst,
            tokens: burst,
            last: None,
            held: 0,
        }
    }

    fn refill(&mut self, now: Instant) {
        if let Some(last) = self.last {
            let earned = if self.period.is_zero() {
                self.burst
            } else {
                now.saturating_duration_since(last).as_secs_f64() / self.period.as_secs_f64()
            };
            self.tokens = (self.tokens + earned).min(self.burst);
        }
        self.last = Some(now);
    }

    /// Whether a line would go through now (without taking it).
    pub fn ready(&self) -> bool {
        let mut probe = self.clone();
        probe.refill(Instant::now());
        probe.tokens >= 1.0
    }

    /// `Some(lines held back since the last one)` when a line may go now.
    pub fn admit(&mut self) -> Option<u64> {
        self.refill(Instant::now());
        if self.tokens < 1.0 {
            self.held += 1;
            return None;
        }
        self.tokens -= 1.0;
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
    fn a_burst_goes_through_then_one_line_per_period() {
        let mut l = LogLimit::with_burst(3, Duration::from_secs(3600));
        assert_eq!([l.admit(), l.admit(), l.admit()], [Some(0); 3]);
        assert!(!l.ready());
        assert_eq!(l.admit(), None);
        assert_eq!(l.held(), 1);
        // A short period refills: the next line carries the count.
        let mut fast = LogLimit::with_burst(2, Duration::from_millis(20));
        fast.admit();
        fast.admit();
        assert_eq!(fast.admit(), None);
        std::thread::sleep(Duration::from_millis(30));
        assert!(fast.ready());
        assert_eq!(fast.admit(), Some(1));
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
