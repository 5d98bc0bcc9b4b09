//! The fault library seen as a diagnosis engineer sees it: the envelope
//! spectrum of a housing accelerometer (the `rotor-rig envelope` pipeline:
//! preset `defect` at 700 rad/s, 1 s settling, 4 s recorded, LP-rear
//! housing y, band 4–6 kHz around the housing resonance). Each defect
//! location's line, at the frequency of its formula (PHYSICS.md §3, written
//! out here again), stands far higher over its local floor than in the
//! healthy rig, and the other locations' lines do not.

use rotor_analysis::envelope::envelope_spectrum;
use rotor_analysis::spectrum::Spectrum;
use rotor_model::sim::Simulation;
use rotor_session::RigSetup;
use std::f64::consts::TAU;

mod common;
use common::{housing_signals, HOUSING_CHANNELS};

/// The envelope spectrum of preset `defect` with `overrides` (dotted keys,
/// as `--set` gives them), as `rotor-rig envelope --duration 4` computes it.
pub fn housing_envelope(overrides: &[(&str, &str)]) -> Spectrum {
    let (signals, fs, _) = housing_signals(overrides);
    let lp_rear_y = HOUSING_CHANNELS
        .iter()
        .position(|c| *c == "lp_rear y")
        .unwrap();
    envelope_spectrum(&signals[lp_rear_y], fs, (4_000.0, 6_000.0)).unwrap()
}

/// A line's height over its local floor, dB: its amplitude over the median
/// of the bins between 1 and 10 Hz away from it.
pub fn height_db(s: &Spectrum, f: f64) -> f64 {
    20.0 * s.line_over_background(f, 1.0, 10.0).unwrap().log10()
}

/// fi, fo and 2·fs of preset `defect` at ω1 = 700 rad/s from the issue's
/// formulas: fi = Nb·ro·|fH − fL|/(ri + ro), fo = Nb·ri·|fH − fL|/(ri + ro),
/// fs = ri·ro·|fH − fL|/((ri + ro)·rr), rr = (ro − ri)/2.
fn lines() -> [(&'static str, f64); 3] {
    let (nb, ri, ro) = (8.0, 0.058, 0.066);
    let (fl, fh) = (700.0 / TAU, 1.28 * 700.0 / TAU);
    let rr = (ro - ri) / 2.0;
    let d = (fh - fl).abs();
    [
        ("inner", nb * ro * d / (ri + ro)),
        ("outer", nb * ri * d / (ri + ro)),
        ("roller", 2.0 * ri * ro * d / ((ri + ro) * rr)),
    ]
}

/// The fault library's sizes (README "Faults"), 20 µm deep: the paper's
/// 10 mm groove on the inner ring (a grown spall), seeded faults as real
/// test benches make them (CWRU: 0.18–0.71 mm) elsewhere: 1 mm on the
/// outer ring, a 0.5 mm spot on the roller (not 10 mm, 40 % of its
/// circumference).
pub const FAULT_LENGTHS: [(&str, &str); 3] = [
    ("inner", "10.0e-3"),
    ("outer", "1.0e-3"),
    ("roller", "0.5e-3"),
];

#[test]
fn each_location_raises_its_own_line_only() {
    let lines = lines();
    // The published ground truth carries the same numbers.
    let setup = RigSetup::preset("defect", &[]).unwrap();
    let truth = rotor_scenario::GroundTruth::of(&Simulation::new(&setup.rig)).frequencies;
    for ((_, f), published) in lines.iter().zip([
        truth.inner_defect_hz,
        truth.outer_defect_hz,
        truth.roller_defect_hz,
    ]) {
        assert!((f - published).abs() < 1e-9 * f, "{f} vs {published}");
    }
    let healthy = housing_envelope(&[("defect.present", "false")]);
    let base: Vec<f64> = lines.iter().map(|(_, f)| height_db(&healthy, *f)).collect();
    let mut failures = vec![];
    for (location, length) in FAULT_LENGTHS {
        let faulty = housing_envelope(&[("defect.location", location), ("defect.length", length)]);
        let rise: Vec<f64> = lines
            .iter()
            .zip(&base)
            .map(|((_, f), b)| height_db(&faulty, *f) - b)
            .collect();
        eprintln!(
            "defect.location={location} defect.length={length}: rise over healthy fi {:+.1} dB, fo {:+.1} dB, 2fs {:+.1} dB",
            rise[0], rise[1], rise[2]
        );
        for ((name, _), r) in lines.iter().zip(&rise) {
            if *name == location && *r < 10.0 {
                failures.push(format!("{location}: own line rises {r:.1} dB"));
            } else if *name != location && *r >= 6.0 {
                failures.push(format!("{location}: the {name} line rises {r:.1} dB"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The height of the line at `f` in dB re 1 m/s² (amplitude, not over the
/// floor).
fn level_db(s: &Spectrum, f: f64) -> f64 {
    20.0 * s.amplitude_at(f).log10()
}

#[test]
fn slip_smears_the_higher_harmonics_more() {
    // Random slip makes the impact times wander (a random walk of the
    // cage's lag): a line at n·fi spreads over a width that grows as n²
    // (PHYSICS.md §3, "Slip"), so the third harmonic loses more height than
    // fi, which still stands clear of its floor.
    let fi = lines()[0].1;
    let plain = housing_envelope(&[]);
    let slipping = housing_envelope(&[("bearing.slip", "0.01")]);
    let loss = |n: f64| level_db(&plain, n * fi) - level_db(&slipping, n * fi);
    let (loss1, loss3) = (loss(1.0), loss(3.0));
    let over_floor = height_db(&slipping, fi);
    eprintln!(
        "bearing.slip=0.01: fi {over_floor:.1} dB over its floor; fi loses {loss1:.1} dB, 3fi loses {loss3:.1} dB"
    );
    assert!(
        over_floor >= 6.0,
        "fi only {over_floor:.1} dB over its floor"
    );
    assert!(loss3 >= 3.0, "3fi loses {loss3:.1} dB");
    assert!(loss3 > loss1, "3fi loses {loss3:.1} dB, fi {loss1:.1} dB");
}

#[test]
fn the_ground_truth_carries_the_slipping_cage() {
    // Without slip the truth's cage angle is the rolling formula
    // (ri·φ1 + ro·φ2)/(ri + ro); with it, the slip's RMS over 2 s (100
    // correlation times) is the configured one within the sampling error.
    let (ri, ro) = (0.058, 0.066);
    for slip in [0.0, 0.01] {
        let over = [("bearing.slip".to_string(), slip.to_string())];
        let setup = RigSetup::preset("defect", &over).unwrap();
        let mut sim = Simulation::new(&setup.rig);
        let (mut sum_sq, mut n) = (0.0, 0);
        for _ in 0..sim.steps_for(2.0) {
            sim.step().unwrap();
            let truth = rotor_scenario::GroundTruth::of(&sim);
            sum_sq += truth.cage_slip * truth.cage_slip;
            n += 1;
            if slip == 0.0 {
                let k = sim.drive.at(sim.time());
                let rolling = ((ri * k.lp.angle + ro * k.hp.angle) / (ri + ro)).rem_euclid(TAU);
                assert!((truth.cage_angle - rolling).abs() < 1e-9);
            }
        }
        let rms = (sum_sq / n as f64).sqrt();
        assert!((rms - slip).abs() <= 0.35 * slip, "slip {slip}: rms {rms}");
        // The lag is there: the cage is no longer where rolling puts it.
        let (lag, _) = sim.cage_slip();
        assert_eq!(lag == 0.0, slip == 0.0, "lag {lag}");
    }
}

#[test]
fn locations_come_from_rig_files_scenarios_and_commands_through_one_check() {
    use rotor_model::command::Command;
    use rotor_model::config::{DefectLocation, DefectParams};
    use rotor_scenario::{Scenario, ScenarioRunner};
    // A roller spot longer than half the roller's circumference, π·rr =
    // π·4 mm, would meet both races at once: refused, naming the field,
    // from the rig file's list as from a command.
    let over = |k: &str, v: &str| [(k.to_string(), v.to_string())];
    let msg = RigSetup::preset("defect", &over("defect.location", "sideways"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("defect.location"), "{msg}");
    let mut text = rotor_model::config::BUILTIN_DEFECT.to_string();
    text.push_str(
        "defects:\n  - { present: true, depth: 5.0e-6, length: 0.02, initial_angle: 0.0, location: roller }\n",
    );
    let msg = RigSetup::from_yaml_str(&text, "x.yaml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("defects[0].length") && msg.contains("half a roller"),
        "{msg}"
    );
    let setup = RigSetup::preset("defect", &[]).unwrap();
    let too_long = DefectParams {
        location: DefectLocation::Roller,
        length: 0.013,
        ..setup.rig.defect
    };
    assert!(Command::Defect(too_long).check(&setup.rig).is_err());
    let fits = DefectParams {
        length: 0.012,
        ..too_long
    };
    assert!(Command::Defect(fits).check(&setup.rig).is_ok());
    // A scenario moves the defect to the outer ring at 0.01 s.
    let scenario = Scenario::from_yaml_str(
        "duration: 0.02\nevents:\n  - { at: 0.01, defect: { present: true, location: outer } }\n",
        "test",
    )
    .unwrap();
    let mut sim = Simulation::new(&setup.rig);
    let mut runner = ScenarioRunner::new(&scenario, &sim).unwrap();
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
    }
    let truth = rotor_scenario::GroundTruth::of(&sim);
    assert_eq!(truth.defect_location, DefectLocation::Outer);
    // Present from the start, moved at 0.01 s: the onset stays 0.
    assert_eq!(truth.defect_onset, 0.0);
    assert_eq!(truth.defect_line_hz, truth.frequencies.outer_defect_hz);
    // Its span is the length over the outer raceway's radius.
    assert!((truth.defect_span - 10e-3 / 0.066).abs() < 1e-12);
}

/// Where the first defect's line sits with the mean slip of preset
/// `defect` under `overrides` (the truth's `slipping_defect_lines`, at the
/// static load).
fn slipping_line(overrides: &[(&str, &str)]) -> f64 {
    let over: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let setup = RigSetup::preset("defect", &over).unwrap();
    rotor_scenario::GroundTruth::of(&Simulation::new(&setup.rig))
        .slipping_defect_lines
        .first_or_zero()
}

#[test]
fn realism_levels_from_the_papers_rig_to_an_engine() {
    // `paper` is the rig as it was: the same spectrum to the last bit.
    // `lab` keeps the default defect clear of the healthy lab rig in the
    // standard envelope, at the line where the slipping cage puts it;
    // `engine` hides it from this plain analysis (its own test,
    // `engine_diagnosis.rs`, holds it to that and to the full procedure).
    let fi = lines()[0].1;
    let plain = housing_envelope(&[]);
    let paper = housing_envelope(&[("realism", "paper")]);
    assert!(
        plain.amplitude == paper.amplitude,
        "realism=paper changed the output"
    );
    assert!((slipping_line(&[("realism", "paper")]) - fi).abs() < 1e-9 * fi);
    let mut report = vec![format!("paper {:.1} dB", height_db(&paper, fi))];
    for level in ["lab", "engine"] {
        let fi = slipping_line(&[("realism", level)]);
        let faulty = housing_envelope(&[("realism", level)]);
        let healthy = housing_envelope(&[("realism", level), ("defect.present", "false")]);
        let (over_floor, over_healthy) = (
            height_db(&faulty, fi),
            level_db(&faulty, fi) - level_db(&healthy, fi),
        );
        report.push(format!(
            "{level} at {fi:.2} Hz: {over_floor:.1} dB ({over_healthy:.1} dB over healthy)"
        ));
        if level == "lab" {
            assert!(
                over_healthy >= 6.0,
                "{level}: {over_healthy:.1} dB over healthy"
            );
        }
    }
    eprintln!("envelope fi over its floor: {}", report.join(", "));
}

#[test]
fn the_ground_truth_dates_a_fault_from_its_onset() {
    use rotor_scenario::{GroundTruth, Scenario, ScenarioRunner};
    // Healthy until the event at 0.01 s, then growing: the onset is the
    // event's time (on the step grid) and stays through the growth.
    let over = [("defect.present".to_string(), "false".to_string())];
    let setup = RigSetup::preset("defect", &over).unwrap();
    let scenario = Scenario::from_yaml_str(
        "duration: 0.03\nevents:\n  - { at: 0.01, defect: { present: true, location: roller, length: 2.0e-3 } }\n  - { at: 0.02, defect_growth: { depth_rate: 1.0e-4, until_depth: 25.0e-6 } }\n",
        "test",
    )
    .unwrap();
    let mut sim = Simulation::new(&setup.rig);
    assert_eq!(GroundTruth::of(&sim).defect_onset, 0.0);
    assert!(!GroundTruth::of(&sim).defect_present);
    let mut runner = ScenarioRunner::new(&scenario, &sim).unwrap();
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
    }
    let truth = GroundTruth::of(&sim);
    assert!(truth.defect_depth > 20e-6, "grown: {}", truth.defect_depth);
    let onset = (0.01 / sim.dt()).round() * sim.dt();
    assert!(
        (truth.defect_onset - onset).abs() < 1e-12,
        "{}",
        truth.defect_onset
    );
    assert_eq!(truth.defect_line_hz, truth.frequencies.roller_defect_hz);
}
