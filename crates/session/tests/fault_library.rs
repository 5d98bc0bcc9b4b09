//! The fault library seen as a diagnosis engineer sees it: the envelope
//! spectrum of a housing accelerometer (the `rotor-rig envelope` pipeline:
//! preset `defect` at 700 rad/s, 1 s settling, 4 s recorded, LP-rear
//! housing y, band 4–6 kHz around the housing resonance). Each defect
//! location's line, at the frequency of its formula (PHYSICS.md §3, written
//! out here again), stands far higher over its local floor than in the
//! healthy rig, and the other locations' lines do not.

use rotor_analysis::envelope::envelope_spectrum;
use rotor_analysis::spectrum::Spectrum;
use rotor_measurement::sensors::SensorBank;
use rotor_model::sim::Simulation;
use rotor_session::RigSetup;
use std::f64::consts::TAU;

/// The envelope spectrum of preset `defect` with `overrides` (dotted keys,
/// as `--set` gives them), as `rotor-rig envelope --duration 4` computes it.
pub fn housing_envelope(overrides: &[(&str, &str)]) -> Spectrum {
    let over: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let setup = RigSetup::preset("defect", &over).unwrap();
    let mut sim = Simulation::new(&setup.rig);
    let mut bank = SensorBank::new(
        setup.rig.solver.time_step,
        &setup.acquisition,
        &setup.sensors,
    )
    .unwrap();
    let fs = bank.sample_rate_hz();
    let settle = sim.steps_for(1.0);
    let samples = (4.0 * fs).round() as usize;
    let mut signal = Vec::with_capacity(samples);
    let mut step = 0;
    while signal.len() < samples {
        sim.step().unwrap();
        step += 1;
        if let Some(frame) = bank.push(sim.last_step_start(), sim.rig()) {
            if step > settle {
                signal.push(frame.accel[1][1]);
            }
        }
    }
    envelope_spectrum(&signal, fs, (4_000.0, 6_000.0)).unwrap()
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
    for (location, _) in lines {
        let faulty = housing_envelope(&[("defect.location", location)]);
        let rise: Vec<f64> = lines
            .iter()
            .zip(&base)
            .map(|((_, f), b)| height_db(&faulty, *f) - b)
            .collect();
        eprintln!(
            "defect.location={location}: rise over healthy fi {:+.1} dB, fo {:+.1} dB, 2fs {:+.1} dB",
            rise[0], rise[1], rise[2]
        );
        for ((name, _), r) in lines.iter().zip(&rise) {
            if *name == location {
                assert!(*r >= 10.0, "{location}: own line rises {r:.1} dB");
            } else {
                assert!(*r < 6.0, "{location}: the {name} line rises {r:.1} dB");
            }
        }
    }
}
