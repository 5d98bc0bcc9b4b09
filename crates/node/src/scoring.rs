//! The live score: the fault reports heard on `fault_reports` against the
//! node's own truth ([`rotor_scoring::LiveScore`], the same definitions as
//! `rotor-rig score`), published on `score` at each state instant, shown as
//! the `diagnosis` status and in the `FINAL` line.

use ros2_glue::inbox::Inbound;
use ros2_glue::logging::Logger;
use rotor_scoring::{JobScore, LiveScore};
use rotor_session::diagnosis::{FaultReport, RigTruth, Score};
use rotor_session::interface::{DiagnosticStatus, Header, KeyValue};

/// The run's score so far.
#[derive(Debug, Default)]
pub struct NodeScore {
    live: LiveScore,
    /// The `detector` of the last report.
    detector: String,
    /// Reports refused (unreadable, bad location), and in this period.
    refused: u64,
    refused_marked: u64,
    last_refusal: String,
    /// Stamp of the newest truth.
    last_truth: Header,
}

impl NodeScore {
    /// Take the reports of a poll; refusals are logged and counted.
    pub fn take(&mut self, inbound: Vec<Inbound<FaultReport>>, log: &Logger) {
        for m in inbound {
            let refusal = match m {
                Inbound::Message(r) => match r.report() {
                    Ok(report) => {
                        self.live.report(report);
                        if self.detector != r.detector {
                            self.detector = r.detector;
                        }
                        continue;
                    }
                    Err(e) => format!("fault_reports: refused: {e}"),
                },
                Inbound::Unreadable(why) => why,
                // Every report counts for the score: one the reader could
                // not hold is a loss, not a superseded command.
                Inbound::ReplacedByNewer(n) => {
                    format!("fault_reports: {n} report(s) lost (the reader's history was full)")
                }
            };
            log.warn(&refusal);
            self.refused += 1;
            self.last_refusal = refusal;
        }
    }

    /// The truth of a state instant; a truth that cannot be scored (never
    /// from the rig itself) is skipped.
    pub fn truth(&mut self, truth: &RigTruth) {
        if let Ok(sample) = truth.sample() {
            self.live.truth(&sample);
            self.last_truth = truth.header.clone();
        }
    }

    /// The score now.
    pub fn score(&self) -> JobScore {
        self.live.score()
    }

    /// The `score` message now.
    pub fn message(&self) -> Score {
        Score::of(&self.score(), self.last_truth.clone(), &self.detector)
    }

    /// The `diagnosis` status: WARN when a report was refused in the
    /// period.
    pub fn status(&mut self, name: String, hardware_id: &str) -> DiagnosticStatus {
        let s = self.score();
        let new_refused = self.refused - self.refused_marked;
        self.refused_marked = self.refused;
        let (level, message) = if new_refused > 0 {
            (
                DiagnosticStatus::WARN,
                format!(
                    "{new_refused} fault report(s) refused: {}",
                    self.last_refusal
                ),
            )
        } else if s.reports == 0 {
            (DiagnosticStatus::OK, "no fault report yet".to_string())
        } else {
            (DiagnosticStatus::OK, self.summary())
        };
        let opt = |v: Option<f64>| v.map_or("nan".to_string(), |x| format!("{x}"));
        DiagnosticStatus {
            level,
            name,
            message,
            hardware_id: hardware_id.to_string(),
            values: vec![
                KeyValue::new("detector", &self.detector),
                KeyValue::new("reports", s.reports),
                KeyValue::new("fault_reports", s.fault_reports),
                KeyValue::new("refused", self.refused),
                KeyValue::new("faulty", s.faulty),
                KeyValue::new("onset_s", opt(s.onset_s)),
                KeyValue::new("detected", s.detected),
                KeyValue::new("delay_s", opt(s.delay_s)),
                KeyValue::new("location_correct", s.location_correct),
                KeyValue::new("false_alarm", s.false_alarm),
            ],
        }
    }

    /// `key=value` pairs of the score, for the status and `FINAL` lines.
    pub fn summary(&self) -> String {
        let s = self.score();
        format!(
            "reports={} fault_reports={} faulty={} detected={} delay_s={} location_correct={} \
             false_alarm={}",
            s.reports,
            s.fault_reports,
            s.faulty,
            s.detected,
            s.delay_s.map_or("nan".to_string(), |d| format!("{d:.3}")),
            s.location_correct,
            s.false_alarm
        )
    }
}
