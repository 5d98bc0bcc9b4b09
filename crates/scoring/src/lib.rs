//! # Scoring fault reports against the ground truth
//!
//! One set of definitions, so that the node's live score, `rotor-rig
//! score` and `rotor-rig evaluate` always agree (README, "Scoring a
//! detector"). Times are ROS stamps in integer nanoseconds, in the time
//! base of the truth's stamps (simulated time in a bag).
//!
//! - a job is **faulty** if its truth has a defect present at some time;
//!   its **onset** is the first such time (the onset the truth states for
//!   the defect, which is exact, not the sample that first shows it);
//!   otherwise it is **healthy**;
//! - **detected**: a faulty job with a `fault = true` report stamped at or
//!   after onset; its **delay** is the first such stamp minus onset;
//! - **location correct**: the first `fault = true` report at or after
//!   onset names the true location (with several defects, any of theirs);
//! - **false alarm**: a healthy job with any `fault = true` report, or a
//!   faulty job with one stamped before onset;
//! - a job has a **healthy stretch** when it is healthy or its onset falls
//!   after its first truth sample;
//! - summary: `detection_rate` = detected / faulty jobs,
//!   `false_alarm_rate` = jobs with a false alarm / jobs with a healthy
//!   stretch, `location_accuracy` = location correct / detected,
//!   `median_delay_s` over the detected jobs, and the counts. A rate whose
//!   denominator is 0 is `None` (JSON `null`).
//!
//! "First" report means the smallest stamp; reports with equal stamps keep
//! the order they were received in.
//!
//! No DDS and no file format here: the callers decode messages into
//! [`TruthSample`] and [`Report`].

use serde::{Deserialize, Serialize};

/// Where a defect sits or a detector places it: the `LOCATION_*` codes of
/// `DefectCommand` and `FaultReport`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Location {
    /// `LOCATION_INNER` 0.
    Inner,
    /// `LOCATION_OUTER` 1.
    Outer,
    /// `LOCATION_ROLLER` 2.
    Roller,
    /// `LOCATION_UNKNOWN` 255 (reports only).
    Unknown,
}

/// A location code that is none of the `LOCATION_*` constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("location code {0} is none of inner 0, outer 1, roller 2, unknown 255")]
pub struct BadLocation(pub u8);

impl Location {
    /// The message code.
    pub fn code(self) -> u8 {
        match self {
            Self::Inner => 0,
            Self::Outer => 1,
            Self::Roller => 2,
            Self::Unknown => 255,
        }
    }

    /// From a message code.
    pub fn from_code(code: u8) -> Result<Self, BadLocation> {
        match code {
            0 => Ok(Self::Inner),
            1 => Ok(Self::Outer),
            2 => Ok(Self::Roller),
            255 => Ok(Self::Unknown),
            c => Err(BadLocation(c)),
        }
    }

    /// The name (as in rig files).
    pub fn name(self) -> &'static str {
        match self {
            Self::Inner => "inner",
            Self::Outer => "outer",
            Self::Roller => "roller",
            Self::Unknown => "unknown",
        }
    }

    fn bit(self) -> u8 {
        1 << match self {
            Self::Inner => 0,
            Self::Outer => 1,
            Self::Roller => 2,
            Self::Unknown => 3,
        }
    }
}

/// One truth instant: its stamp and each defect present then.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthSample {
    /// Stamp, ns.
    pub stamp_ns: i64,
    /// Each defect present: where it is and its onset stamp, ns.
    pub defects: Vec<(Location, i64)>,
}

/// One fault report, as the scoring needs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Report {
    /// Stamp, ns.
    pub stamp_ns: i64,
    /// The detector says fault.
    pub fault: bool,
    /// Where it places it.
    pub location: Location,
}

/// What a job's truth comes to, built sample by sample
/// ([`TruthSummary::observe`]), in any order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TruthSummary {
    /// Stamp of the first truth sample, ns (`None` before one).
    pub start_ns: Option<i64>,
    /// Stamp of the last truth sample, ns.
    pub end_ns: Option<i64>,
    /// The earliest onset of a defect present in any sample, ns.
    pub onset_ns: Option<i64>,
    locations: u8,
}

impl TruthSummary {
    /// Take one truth sample into account.
    pub fn observe(&mut self, sample: &TruthSample) {
        let t = sample.stamp_ns;
        self.start_ns = Some(self.start_ns.map_or(t, |s| s.min(t)));
        self.end_ns = Some(self.end_ns.map_or(t, |e| e.max(t)));
        for &(location, onset) in &sample.defects {
            self.locations |= location.bit();
            self.onset_ns = Some(self.onset_ns.map_or(onset, |o| o.min(onset)));
        }
    }

    /// Whether a defect was present at some time.
    pub fn faulty(&self) -> bool {
        self.onset_ns.is_some()
    }

    /// Whether a defect was ever present at `location`.
    pub fn had(&self, location: Location) -> bool {
        self.locations & location.bit() != 0
    }

    /// Whether the job is healthy, or healthy before its onset.
    pub fn healthy_stretch(&self) -> bool {
        match (self.onset_ns, self.start_ns) {
            (None, _) => true,
            (Some(onset), Some(start)) => onset > start,
            (Some(_), None) => false,
        }
    }
}

/// The score of one job.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JobScore {
    /// A defect was present at some time.
    pub faulty: bool,
    /// Onset, s of the stamps (`None` when healthy).
    pub onset_s: Option<f64>,
    /// The job is healthy, or healthy before its onset.
    pub healthy_stretch: bool,
    /// A `fault = true` report at or after onset.
    pub detected: bool,
    /// Its stamp minus onset, s.
    pub delay_s: Option<f64>,
    /// The first such report named a location of the truth.
    pub location_correct: bool,
    /// A `fault = true` report while the truth was healthy.
    pub false_alarm: bool,
    /// Reports scored.
    pub reports: u64,
    /// Of which `fault = true`.
    pub fault_reports: u64,
}

/// Nanoseconds as seconds.
fn seconds(ns: i64) -> f64 {
    ns as f64 / 1e9
}

/// Score one job: its truth and its reports (in the order received).
pub fn score_job<'a>(
    truth: &TruthSummary,
    reports: impl IntoIterator<Item = &'a Report>,
) -> JobScore {
    let mut n = 0_u64;
    let mut faults = 0_u64;
    let mut false_alarm = false;
    // The first fault report at or after onset: the smallest stamp, the
    // first received among equals.
    let mut first_after: Option<Report> = None;
    for r in reports {
        n += 1;
        if !r.fault {
            continue;
        }
        faults += 1;
        match truth.onset_ns {
            Some(onset) if r.stamp_ns >= onset => {
                if first_after.is_none_or(|f| r.stamp_ns < f.stamp_ns) {
                    first_after = Some(*r);
                }
            }
            _ => false_alarm = true,
        }
    }
    let delay_s = match (first_after, truth.onset_ns) {
        (Some(r), Some(onset)) => Some(seconds(r.stamp_ns - onset)),
        _ => None,
    };
    JobScore {
        faulty: truth.faulty(),
        onset_s: truth.onset_ns.map(seconds),
        healthy_stretch: truth.healthy_stretch(),
        detected: first_after.is_some(),
        delay_s,
        location_correct: first_after.is_some_and(|r| truth.had(r.location)),
        false_alarm,
        reports: n,
        fault_reports: faults,
    }
}

/// The scores of a set of jobs summed up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Jobs scored.
    pub jobs: usize,
    /// Faulty jobs.
    pub faulty_jobs: usize,
    /// Jobs with a healthy stretch.
    pub healthy_stretch_jobs: usize,
    /// Faulty jobs detected.
    pub detected: usize,
    /// Detected jobs whose location was correct.
    pub location_correct: usize,
    /// Jobs with a false alarm.
    pub false_alarms: usize,
    /// detected / faulty_jobs.
    pub detection_rate: Option<f64>,
    /// false_alarms / healthy_stretch_jobs.
    pub false_alarm_rate: Option<f64>,
    /// location_correct / detected.
    pub location_accuracy: Option<f64>,
    /// Median delay of the detected jobs, s (the mean of the middle two for
    /// an even count).
    pub median_delay_s: Option<f64>,
}

fn ratio(num: usize, den: usize) -> Option<f64> {
    (den > 0).then(|| num as f64 / den as f64)
}

/// The median of `values` (`None` for none).
pub fn median(values: &mut [f64]) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(values[n / 2]),
        _ => Some(0.5 * (values[n / 2 - 1] + values[n / 2])),
    }
}

/// Sum up job scores.
pub fn summarize<'a>(jobs: impl IntoIterator<Item = &'a JobScore>) -> Summary {
    let jobs: Vec<&JobScore> = jobs.into_iter().collect();
    let count = |f: fn(&JobScore) -> bool| jobs.iter().filter(|j| f(j)).count();
    let faulty_jobs = count(|j| j.faulty);
    let healthy_stretch_jobs = count(|j| j.healthy_stretch);
    let detected = count(|j| j.detected);
    let location_correct = count(|j| j.detected && j.location_correct);
    let false_alarms = count(|j| j.false_alarm);
    let mut delays: Vec<f64> = jobs.iter().filter_map(|j| j.delay_s).collect();
    Summary {
        jobs: jobs.len(),
        faulty_jobs,
        healthy_stretch_jobs,
        detected,
        location_correct,
        false_alarms,
        detection_rate: ratio(detected, faulty_jobs),
        false_alarm_rate: ratio(false_alarms, healthy_stretch_jobs),
        location_accuracy: ratio(location_correct, detected),
        median_delay_s: median(&mut delays),
    }
}

/// Most `fault = true` reports a [`LiveScore`] keeps (at 2 reports a
/// second, 14 hours of faults); later ones are counted as reports but not
/// kept, so a score of a longer run rests on its first reports.
pub const MAX_KEPT_FAULT_REPORTS: usize = 100_000;

/// A job scored while it runs: truth and reports arrive in any order; the
/// score is recomputed from what arrived ([`LiveScore::score`]).
#[derive(Debug, Clone, Default)]
pub struct LiveScore {
    truth: TruthSummary,
    /// The `fault = true` reports, in the order received.
    faults: Vec<Report>,
    /// Reports with `fault = false` (only counted).
    no_fault_reports: u64,
    /// Fault reports beyond [`MAX_KEPT_FAULT_REPORTS`].
    dropped: u64,
}

impl LiveScore {
    /// A job with nothing seen yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// A truth sample.
    pub fn truth(&mut self, sample: &TruthSample) {
        self.truth.observe(sample);
    }

    /// A report.
    pub fn report(&mut self, report: Report) {
        if !report.fault {
            self.no_fault_reports += 1;
        } else if self.faults.len() < MAX_KEPT_FAULT_REPORTS {
            self.faults.push(report);
        } else {
            self.dropped += 1;
        }
    }

    /// Fault reports received beyond [`MAX_KEPT_FAULT_REPORTS`].
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The score of what arrived so far.
    pub fn score(&self) -> JobScore {
        let mut s = score_job(&self.truth, &self.faults);
        s.reports += self.no_fault_reports + self.dropped;
        s.fault_reports += self.dropped;
        s
    }
}

#[cfg(test)]
mod tests;
