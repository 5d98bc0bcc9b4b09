//! The messages of the diagnosis loop, as plain serde structs laid out as
//! their `.msg` (like [`crate::interface`]), and how they become what
//! [`rotor_scoring`] scores:
//!
//! - [`RigTruth`] `rotor_rig_msgs/msg/RigTruth` (with [`DefectTruth`]): what
//!   a real rig would not tell a detector, on `/rig/truth`;
//! - [`FaultReport`] `rotor_rig_msgs/msg/FaultReport`: a detector's
//!   verdict, on `/rig/fault_reports`;
//! - [`Score`] `rotor_rig_msgs/msg/Score`: the running score, on
//!   `/rig/score`.

use std::f64::consts::TAU;

use rotor_model::config::DefectLocation;
use rotor_model::sim::Simulation;
use rotor_scenario::GroundTruth;
use rotor_scoring::{BadLocation, JobScore, Location, Report, TruthSample};
use serde::{Deserialize, Serialize};

use crate::interface::Header;

/// rotor_rig_msgs/msg/DefectTruth (see `msg/msg/DefectTruth.msg`).
#[allow(missing_docs)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DefectTruth {
    pub location: u8,
    pub depth_m: f64,
    pub length_m: f64,
    pub span_rad: f64,
    pub angle_rad: f64,
    pub onset_s: f64,
    pub line_hz: f64,
}

/// rotor_rig_msgs/msg/RigTruth (see `msg/msg/RigTruth.msg`).
#[allow(missing_docs)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RigTruth {
    pub header: Header,
    pub sim_time_s: f64,
    pub defects: Vec<DefectTruth>,
    pub cage_angle_rad: f64,
    pub cage_slip: f64,
    pub cage_freq_hz: f64,
    pub inner_defect_freq_hz: f64,
    pub outer_defect_freq_hz: f64,
    pub roller_spin_freq_hz: f64,
    pub roller_defect_freq_hz: f64,
    pub roller_pass_freq_hz: f64,
    pub mean_slip: f64,
    /// At most [`rotor_model::frequencies::DefectLines::CAPACITY`] lines.
    pub slipping_defect_lines_hz: Vec<f64>,
    pub life_s: f64,
    pub degradation_onset_life_s: f64,
    pub remaining_useful_life_s: f64,
}

/// rotor_rig_msgs/msg/FaultReport (see `msg/msg/FaultReport.msg`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultReport {
    /// Stamp of the newest sample the verdict rests on.
    pub header: Header,
    /// Who says it.
    pub detector: String,
    /// A fault now.
    pub fault: bool,
    /// `LOCATION_*`.
    pub location: u8,
    /// The line found, Hz (NaN if none).
    pub frequency_hz: f64,
    /// 0 to 1.
    pub confidence: f64,
}

impl FaultReport {
    /// `LOCATION_UNKNOWN`.
    pub const LOCATION_UNKNOWN: u8 = 255;
}

/// rotor_rig_msgs/msg/Score (see `msg/msg/Score.msg`).
#[allow(missing_docs)]
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Score {
    pub header: Header,
    pub detector: String,
    pub reports: u64,
    pub fault_reports: u64,
    pub faulty: bool,
    pub onset_s: f64,
    pub detected: bool,
    pub delay_s: f64,
    pub location_correct: bool,
    pub false_alarm: bool,
}

impl Score {
    /// The message of a job's score at `header`, last report from `detector`.
    pub fn of(score: &JobScore, header: Header, detector: &str) -> Self {
        Self {
            header,
            detector: detector.to_string(),
            reports: score.reports,
            fault_reports: score.fault_reports,
            faulty: score.faulty,
            onset_s: score.onset_s.unwrap_or(f64::NAN),
            detected: score.detected,
            delay_s: score.delay_s.unwrap_or(f64::NAN),
            location_correct: score.location_correct,
            false_alarm: score.false_alarm,
        }
    }
}

impl RigTruth {
    /// The truth message of `sim` now, `truth` being its [`GroundTruth`]
    /// (taken at the same instant), stamped `header`, at simulated time
    /// `sim_time_s`: every defect of the bearing (the first with its
    /// onset, the rig file's further ones present from the start).
    pub fn of(sim: &Simulation, truth: &GroundTruth, header: Header, sim_time_s: f64) -> Self {
        let f = &truth.frequencies;
        let bearing = &sim.rig().bearing;
        let params = &sim.rig().config.bearing;
        let first_onset = sim.defect_onset().unwrap_or(0.0);
        let defects = bearing
            .defect
            .iter()
            .map(|d| (d, first_onset))
            .chain(bearing.more_defects.iter().map(|d| (d, 0.0)))
            .map(|(d, onset_s)| DefectTruth {
                location: d.location.code(),
                depth_m: d.depth,
                length_m: d.length(params),
                span_rad: d.span,
                angle_rad: (match d.location {
                    DefectLocation::Inner => truth.lp_angle,
                    DefectLocation::Outer => truth.hp_angle,
                    DefectLocation::Roller => truth.roller_spin_angle,
                } + d.initial_angle)
                    .rem_euclid(TAU),
                onset_s,
                // A waviness may make up to three lines, or none
                // (PHYSICS.md §3): the message carries the first, 0 for none.
                line_hz: f.defect_lines(d.location, d.waves).first_or_zero(),
            })
            .collect();
        Self {
            header,
            sim_time_s,
            defects,
            cage_angle_rad: truth.cage_angle,
            cage_slip: truth.cage_slip,
            cage_freq_hz: f.cage_hz,
            inner_defect_freq_hz: f.inner_defect_hz,
            outer_defect_freq_hz: f.outer_defect_hz,
            roller_spin_freq_hz: f.roller_spin_hz,
            roller_defect_freq_hz: f.roller_defect_hz,
            roller_pass_freq_hz: f.varying_compliance_hz,
            mean_slip: truth.mean_slip,
            slipping_defect_lines_hz: truth.slipping_defect_lines.as_slice().to_vec(),
            life_s: truth.life.map_or(f64::NAN, |l| l.life_s),
            degradation_onset_life_s: truth.life.map_or(f64::NAN, |l| l.onset_life_s),
            remaining_useful_life_s: truth.life.map_or(f64::NAN, |l| l.remaining_useful_life_s),
        }
    }
}

/// A truth message that cannot be scored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    /// A defect's location code is not a defect location.
    #[error("truth at {stamp_ns} ns: defect {index}: {source}")]
    Location {
        /// The message's stamp.
        stamp_ns: i64,
        /// Which defect.
        index: usize,
        /// The code.
        source: BadLocation,
    },
    /// A time is not finite.
    #[error("truth at {stamp_ns} ns: {what} = {value} is not finite")]
    Time {
        /// The message's stamp.
        stamp_ns: i64,
        /// Which field.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Seconds as whole nanoseconds.
fn nanos(s: f64) -> i64 {
    (s * 1e9).round() as i64
}

impl RigTruth {
    /// The scoring's view: the stamp, and each defect with its onset in
    /// the stamps' time base (the stamp minus the simulated time since the
    /// onset).
    pub fn sample(&self) -> Result<TruthSample, TruthError> {
        let stamp_ns = self.header.stamp.to_nanos();
        let finite = |what, value: f64| {
            if value.is_finite() {
                Ok(value)
            } else {
                Err(TruthError::Time {
                    stamp_ns,
                    what,
                    value,
                })
            }
        };
        // Stamps are the simulated time plus a fixed offset (0 in a bag).
        let offset = stamp_ns - nanos(finite("sim_time_s", self.sim_time_s)?);
        let defects = self
            .defects
            .iter()
            .enumerate()
            .map(|(index, d)| {
                let location =
                    Location::from_code(d.location).map_err(|source| TruthError::Location {
                        stamp_ns,
                        index,
                        source,
                    })?;
                if location == Location::Unknown {
                    return Err(TruthError::Location {
                        stamp_ns,
                        index,
                        source: BadLocation(d.location),
                    });
                }
                Ok((location, offset + nanos(finite("onset_s", d.onset_s)?)))
            })
            .collect::<Result<_, _>>()?;
        Ok(TruthSample { stamp_ns, defects })
    }
}

impl FaultReport {
    /// The scoring's view (a bad location code is refused, naming it).
    pub fn report(&self) -> Result<Report, BadLocation> {
        Ok(Report {
            stamp_ns: self.header.stamp.to_nanos(),
            fault: self.fault,
            location: Location::from_code(self.location)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::Time;

    #[test]
    fn onset_moves_into_the_stamps_time_base() {
        // Stamped 100.25 s on a wall-clock base at simulated 2.25 s: the
        // base is 98 s ahead, so an onset at 1.5 s is stamped 99.5 s.
        let t = RigTruth {
            header: Header {
                stamp: Time {
                    sec: 100,
                    nanosec: 250_000_000,
                },
                frame_id: "rig".into(),
            },
            sim_time_s: 2.25,
            defects: vec![DefectTruth {
                location: 1,
                onset_s: 1.5,
                ..Default::default()
            }],
            ..Default::default()
        };
        let s = t.sample().unwrap();
        assert_eq!(s.stamp_ns, 100_250_000_000);
        assert_eq!(s.defects, vec![(Location::Outer, 99_500_000_000)]);
    }

    #[test]
    fn bad_codes_and_times_are_refused_by_name() {
        let mut t = RigTruth {
            defects: vec![DefectTruth {
                location: 7,
                ..Default::default()
            }],
            ..Default::default()
        };
        assert!(t.sample().unwrap_err().to_string().contains("code 7"));
        t.defects[0].location = 255;
        assert!(t.sample().is_err());
        t.defects[0].location = 0;
        t.defects[0].onset_s = f64::NAN;
        assert!(t.sample().unwrap_err().to_string().contains("onset_s"));
        let r = FaultReport {
            location: 9,
            ..Default::default()
        };
        assert_eq!(r.report(), Err(BadLocation(9)));
    }
}
