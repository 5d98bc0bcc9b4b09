//! A scenario's fault onset through the sensors: fi shows in the envelope
//! only after the onset, and the ground truth switches at the same sample
//! as the model. (The scenario crate's own tests, the file format and the
//! runner on the plant, are beside it: crates/scenario/tests/.)

use rotor_analysis::envelope::envelope_spectrum;
use rotor_analysis::spectrum::Spectrum;
use rotor_model::sim::Simulation;
use rotor_scenario::{GroundTruth, Scenario, ScenarioRunner};
use rotor_session::RigSetup;

fn scenario(text: &str) -> Scenario {
    Scenario::from_yaml_str(text, "test.yaml").unwrap_or_else(|e| panic!("{e}"))
}

/// Height of the line at `f` over the median of the spectrum within
/// ±40 Hz of it (leaving out ±3 Hz around the line).
fn line_over_background(s: &Spectrum, f: f64) -> f64 {
    s.line_over_background(f, 3.0, 40.0).expect("a background")
}

#[test]
fn fault_onset_shows_fi_only_after_it_and_the_truth_switches_with_the_model() {
    let onset = 0.8;
    let s = scenario(&format!(
        "rig: defect\nset: {{ defect.present: false }}\nduration: 1.5\nspeed:\n  - {{ hold: 700.0, for: 1.5 }}\nevents:\n  - {{ at: {onset}, defect: {{ present: true, depth: 20.0e-6, length: 10.0e-3 }} }}\n"
    ));
    let setup = s.rig_with("sfd", &[], RigSetup::load).unwrap();
    let config = &setup.rig;
    let mut sim = Simulation::new(config);
    let mut runner = ScenarioRunner::new(&s, &sim).unwrap();
    let mut bank = setup.sensor_bank().unwrap();
    let (mut times, mut accel, mut truth, mut model) = (vec![], vec![], vec![], vec![]);
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
        if let Some(frame) = bank.sample(&sim) {
            times.push(frame.time);
            accel.push(frame.accel[1][1]);
            truth.push(GroundTruth::of(&sim));
            model.push(sim.rig().bearing.defect.is_some());
        }
    }
    let fs = bank.sample_rate_hz();
    assert_eq!(times.len(), 38_400);
    // The truth switches once, at the same sample as the model, and that
    // sample is the first one the defective model produced: 1/fs after
    // the onset.
    let first = truth.iter().position(|g| g.defect_present).unwrap();
    assert!(truth[first..].iter().all(|g| g.defect_present));
    assert_eq!(model.iter().position(|&m| m), Some(first));
    assert!(truth
        .iter()
        .zip(&model)
        .all(|(g, m)| g.defect_present == *m));
    assert!(
        (times[first] - (onset + 1.0 / fs)).abs() < 1e-9,
        "{}",
        times[first]
    );
    assert_eq!(truth[first].defect_depth, 20e-6);
    assert_eq!(truth[first - 1].defect_depth, 0.0);

    let fi = truth[first].frequencies.inner_defect_hz;
    let band = setup
        .sensors
        .accelerometers
        .housing_resonance
        .envelope_band_hz();
    let n = 16_384;
    let before = envelope_spectrum(&accel[first - n..first], fs, band).unwrap();
    // After the filters' ring-down (a few ms), a window of the same length.
    let start = first + 512;
    let after = envelope_spectrum(&accel[start..start + n], fs, band).unwrap();
    let (b, a) = (
        line_over_background(&before, fi),
        line_over_background(&after, fi),
    );
    eprintln!("fi = {fi:.2} Hz: line/background before {b:.2}, after {a:.1}");
    assert!(b < 4.0, "before the onset: {b}");
    assert!(a > 10.0, "after the onset: {a}");
    assert!(after.amplitude_at(fi) > 50.0 * before.amplitude_at(fi));
}
