//! Every expected value below is worked out by hand from the definitions
//! in the crate documentation.

use super::*;

const S: i64 = 1_000_000_000;

/// Truth at 20 Hz from 0 to `end_s`, with a defect at `location` from
/// `onset_s` on (sampled from the next 50 ms instant, as the rig does).
fn truth(end_s: f64, defect: Option<(Location, f64)>) -> TruthSummary {
    let mut t = TruthSummary::default();
    let steps = (end_s * 20.0).round() as i64;
    for k in 0..=steps {
        let stamp_ns = k * S / 20;
        let defects = match defect {
            Some((loc, onset)) if stamp_ns as f64 * 1e-9 > onset => {
                vec![(loc, (onset * 1e9).round() as i64)]
            }
            _ => vec![],
        };
        t.observe(&TruthSample { stamp_ns, defects });
    }
    t
}

/// Reports twice a second from 0.5 s to `end_s`: fault from `from_s` on.
fn reports(end_s: f64, from_s: Option<f64>, location: Location) -> Vec<Report> {
    (1..=(end_s * 2.0).round() as i64)
        .map(|k| {
            let stamp_ns = k * S / 2;
            Report {
                stamp_ns,
                fault: from_s.is_some_and(|f| stamp_ns as f64 * 1e-9 >= f),
                location,
            }
        })
        .collect()
}

#[test]
fn inner_fault_found_half_a_second_after_onset() {
    // Defect at 0.3 s; reports at 0.5, 1.0, …, 2.0 s, fault from 0.8 s:
    // the first fault report is at 1.0 s, delay 0.7 s, inner is right,
    // none before onset.
    let t = truth(2.0, Some((Location::Inner, 0.3)));
    let r = reports(2.0, Some(0.8), Location::Inner);
    let s = score_job(&t, &r);
    assert!(s.faulty && s.detected && s.location_correct && !s.false_alarm);
    assert!(s.healthy_stretch);
    assert_eq!(s.onset_s, Some(0.3));
    assert!((s.delay_s.unwrap() - 0.7).abs() < 1e-12);
    assert_eq!((s.reports, s.fault_reports), (4, 3));
}

#[test]
fn a_fault_before_onset_is_a_false_alarm_and_the_wrong_place_is_counted() {
    // Defect (outer) at 1.2 s; fault said from 0.5 s on, inner: the 0.5 s
    // and 1.0 s reports are before onset (false alarm), the 1.5 s one is
    // the first after: delay 0.3 s, inner is not outer.
    let t = truth(2.0, Some((Location::Outer, 1.2)));
    let r = reports(2.0, Some(0.5), Location::Inner);
    let s = score_job(&t, &r);
    assert!(s.detected && s.false_alarm && !s.location_correct);
    assert!((s.delay_s.unwrap() - 0.3).abs() < 1e-12);
}

#[test]
fn a_report_at_onset_counts_with_delay_zero() {
    let t = truth(2.0, Some((Location::Roller, 1.0)));
    let r = reports(2.0, Some(1.0), Location::Roller);
    let s = score_job(&t, &r);
    assert!(s.detected && s.location_correct && !s.false_alarm);
    assert_eq!(s.delay_s, Some(0.0));
}

#[test]
fn healthy_job_silent_and_noisy() {
    let t = truth(2.0, None);
    let quiet = score_job(&t, &reports(2.0, None, Location::Unknown));
    assert!(!quiet.faulty && !quiet.detected && !quiet.false_alarm);
    assert!(quiet.healthy_stretch);
    assert_eq!((quiet.onset_s, quiet.delay_s), (None, None));
    let noisy = score_job(&t, &reports(2.0, Some(1.9), Location::Inner));
    // The 2.0 s report says fault in a healthy job.
    assert!(noisy.false_alarm && !noisy.detected);
    assert_eq!(noisy.fault_reports, 1);
}

#[test]
fn defect_from_the_start_has_no_healthy_stretch() {
    // Present at 0 (onset 0 at the first sample 0): no healthy stretch;
    // never reported: not detected.
    let mut t = TruthSummary::default();
    for k in 0..=40 {
        t.observe(&TruthSample {
            stamp_ns: k * S / 20,
            defects: vec![(Location::Inner, 0)],
        });
    }
    let s = score_job(&t, &reports(2.0, None, Location::Unknown));
    assert!(s.faulty && !s.healthy_stretch && !s.detected && !s.false_alarm);
}

#[test]
fn several_defects_any_of_their_locations_is_right() {
    let mut t = TruthSummary::default();
    t.observe(&TruthSample {
        stamp_ns: 0,
        defects: vec![],
    });
    t.observe(&TruthSample {
        stamp_ns: S,
        defects: vec![(Location::Inner, S / 2), (Location::Roller, S / 2)],
    });
    let r = [Report {
        stamp_ns: S,
        fault: true,
        location: Location::Roller,
    }];
    let s = score_job(&t, &r);
    assert!(s.location_correct);
    assert_eq!(s.delay_s, Some(0.5));
}

#[test]
fn the_first_report_is_by_stamp_not_by_arrival() {
    // Onset 1 s. Received: fault outer at 1.5 s, then fault inner at 1.2 s
    // (late). The first by stamp is 1.2 s inner: delay 0.2, inner right.
    let t = truth(2.0, Some((Location::Inner, 1.0)));
    let r = [
        Report {
            stamp_ns: 3 * S / 2,
            fault: true,
            location: Location::Outer,
        },
        Report {
            stamp_ns: 6 * S / 5,
            fault: true,
            location: Location::Inner,
        },
    ];
    let s = score_job(&t, &r);
    assert!(s.location_correct);
    assert!((s.delay_s.unwrap() - 0.2).abs() < 1e-12);
}

#[test]
fn summary_of_four_jobs_by_hand() {
    // Job 0: inner at 0.3, found at 1.0 (delay 0.7), right place.
    // Job 1: outer at 1.2, fault from 0.5 inner: detected (delay 0.3),
    //        wrong place, false alarm.
    // Job 2: healthy, silent. Job 3: healthy, a fault at 2.0: false alarm.
    let jobs = [
        score_job(
            &truth(2.0, Some((Location::Inner, 0.3))),
            &reports(2.0, Some(0.8), Location::Inner),
        ),
        score_job(
            &truth(2.0, Some((Location::Outer, 1.2))),
            &reports(2.0, Some(0.5), Location::Inner),
        ),
        score_job(&truth(2.0, None), &reports(2.0, None, Location::Unknown)),
        score_job(&truth(2.0, None), &reports(2.0, Some(1.9), Location::Inner)),
    ];
    let s = summarize(&jobs);
    assert_eq!(s.jobs, 4);
    assert_eq!(s.faulty_jobs, 2);
    assert_eq!(s.healthy_stretch_jobs, 4);
    assert_eq!(s.detected, 2);
    assert_eq!(s.location_correct, 1);
    assert_eq!(s.false_alarms, 2);
    assert_eq!(s.detection_rate, Some(1.0));
    assert_eq!(s.false_alarm_rate, Some(0.5));
    assert_eq!(s.location_accuracy, Some(0.5));
    // Median of 0.7 and 0.3: 0.5.
    assert!((s.median_delay_s.unwrap() - 0.5).abs() < 1e-12);
    let json = serde_json::to_value(s).unwrap();
    assert_eq!(json["false_alarm_rate"], 0.5);
}

#[test]
fn rates_without_a_denominator_are_none() {
    let s = summarize(&[score_job(
        &truth(1.0, None),
        &reports(1.0, None, Location::Unknown),
    )]);
    assert_eq!(s.detection_rate, None);
    assert_eq!(s.location_accuracy, None);
    assert_eq!(s.median_delay_s, None);
    assert_eq!(s.false_alarm_rate, Some(0.0));
    assert_eq!(
        serde_json::to_value(s).unwrap()["detection_rate"],
        serde_json::Value::Null
    );
}

#[test]
fn median_odd_and_even() {
    assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
    assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
    assert_eq!(median(&mut []), None);
}

#[test]
fn live_score_agrees_with_the_batch_and_takes_reports_before_truth() {
    // Reports first (a detector ahead of the truth it is scored on), then
    // the truth: the same as job 1 of the summary.
    let mut live = LiveScore::new();
    for r in reports(2.0, Some(0.5), Location::Inner) {
        live.report(r);
    }
    let t = truth(2.0, Some((Location::Outer, 1.2)));
    // Re-observe the same samples through the live score.
    for k in 0..=40 {
        let stamp_ns = k * S / 20;
        let defects = if stamp_ns > 6 * S / 5 {
            vec![(Location::Outer, 6 * S / 5)]
        } else {
            vec![]
        };
        live.truth(&TruthSample { stamp_ns, defects });
    }
    let batch = score_job(&t, &reports(2.0, Some(0.5), Location::Inner));
    assert_eq!(live.score(), batch);
    assert_eq!(live.score().reports, 4);
}

#[test]
fn location_codes_round_trip_and_others_are_refused() {
    for l in [
        Location::Inner,
        Location::Outer,
        Location::Roller,
        Location::Unknown,
    ] {
        assert_eq!(Location::from_code(l.code()), Ok(l));
    }
    assert_eq!(Location::from_code(3), Err(BadLocation(3)));
}
