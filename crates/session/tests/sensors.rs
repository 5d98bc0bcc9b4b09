//! The sensors on the whole rig (the chains' own oracles — closed-form
//! filter gains, aliasing, ADC, probe range, noise density — are in
//! `crates/measurement/tests/chain.rs`): reproducibility by seed through a
//! rig file, the ideal kind against the model, the `sensors:` section's
//! defaults and rules, and the envelope spectrum of the housing
//! acceleration (fi for the faulty rig, not for the healthy one).

use rotor_analysis::envelope::envelope_spectrum;
use rotor_analysis::peaks::largest_peaks;
use rotor_analysis::spectrum::Spectrum;
use rotor_measurement::config::{SensorKind, SensorsConfig, STANDARD_GRAVITY};
use rotor_measurement::sensors::SensorFrame;
use rotor_model::sim::{Observation, Simulation};
use rotor_scenario::GroundTruth;
use rotor_session::RigSetup;
use std::f64::consts::PI;

const FS: f64 = 25_600.0;

/// Observations of the faulty preset for `steps` steps after 0.05 s.
fn observations(steps: usize) -> (RigSetup, Simulation, Vec<Observation>) {
    let config = RigSetup::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config.rig);
    sim.advance(0.05).unwrap();
    let obs = (0..steps)
        .map(|_| {
            sim.step().unwrap();
            sim.observe()
        })
        .collect();
    (config, sim, obs)
}

fn frames(config: &RigSetup, sim: &Simulation, obs: &[Observation]) -> Vec<SensorFrame> {
    let mut bank = config.sensor_bank().unwrap();
    obs.iter().filter_map(|o| bank.push(o, sim.rig())).collect()
}

#[test]
fn runs_are_reproducible_by_seed() {
    let (setup, sim, obs) = observations(2_048);
    let with = |seed: u64, noise: bool| {
        let mut c = setup.clone();
        c.sensors.seed = seed;
        c.sensors.accelerometers.noise.enabled = noise;
        c.sensors.probes.noise.enabled = noise;
        frames(&c, &sim, &obs)
    };
    let (a, b) = (with(1, false), with(2, false));
    assert_eq!(a.len(), 1_024);
    assert_eq!(a, b, "noise off: the seed does not matter");
    let (c, d) = (with(7, true), with(7, true));
    assert_eq!(c, d, "noise on, same seed: sample for sample");
    let e = with(8, true);
    assert_ne!(c, e, "another seed, other noise");
    assert_ne!(a, c);
    // Every channel has its own stream: the noise of two channels of one
    // seed differs, and a channel's noise does not depend on the others.
    let noise_of = |frames: &[SensorFrame], axis: usize| -> Vec<f64> {
        frames
            .iter()
            .zip(&a)
            .map(|(f, q)| f.accel[0][axis] - q.accel[0][axis])
            .collect()
    };
    assert_ne!(noise_of(&c, 0), noise_of(&c, 1));
    let noise_only = |frames: &[SensorFrame], quiet: &[SensorFrame]| -> Vec<f64> {
        frames
            .iter()
            .zip(quiet)
            .map(|(f, q)| f.accel[0][0] - q.accel[0][0])
            .collect()
    };
    let mut one = setup.clone();
    one.sensors.seed = 7;
    one.sensors.accelerometers.noise.enabled = true;
    one.sensors.probes.noise.enabled = false;
    let alone = frames(&one, &sim, &obs);
    assert_eq!(
        noise_only(&alone, &a),
        noise_only(&c, &a),
        "channel lp_front x has the same noise with or without probe noise"
    );
}

#[test]
fn ideal_kind_samples_every_dth_physical_value_at_the_output_rate() {
    let (setup, sim, obs) = observations(64);
    let mut config = setup.clone();
    config.sensors.kind = SensorKind::Ideal;
    let f = frames(&config, &sim, &obs);
    assert_eq!(f.len(), 32);
    for (n, frame) in f.iter().enumerate() {
        let o = &obs[2 * n + 1];
        assert_eq!(frame.time, o.time);
        // Frames fall on the output grid n/fs (the run started on it).
        let k = frame.time * FS;
        assert!((k - k.round()).abs() < 1e-6, "{}", frame.time);
        let (ax, ay) = sim.rig().supports()[1].point.of(&o.accel);
        let (x, y) = sim.rig().supports()[2].point.of(&o.state[..8]);
        assert_eq!(frame.accel[1], [ax, ay]);
        assert_eq!(frame.probe[2], [x, y]);
    }
    // The realistic bank reads the same quantities, with its gap.
    let real = frames(&setup, &sim, &obs);
    let gap = setup.sensors.probes.gap;
    assert!((real[20].probe[0][1] - gap - f[20].probe[0][1]).abs() < 1e-6);
}

#[test]
fn sensors_section_defaults_and_rules() {
    // The shipped files spell out the defaults; preset sfd's rattling
    // bearing (peaks near 160 g) takes 10 mV/g accelerometers instead.
    let c = RigSetup::preset("defect", &[]).unwrap();
    assert_eq!(c.sensors, SensorsConfig::default());
    let mut c = RigSetup::preset("sfd", &[]).unwrap();
    assert_eq!(
        c.sensors.accelerometers.sensitivity,
        0.01 / STANDARD_GRAVITY
    );
    c.sensors.accelerometers.sensitivity = 0.1 / STANDARD_GRAVITY;
    assert_eq!(c.sensors, SensorsConfig::default());
    // A file without the section loads with them.
    let text = rotor_model::config::BUILTIN_DEFECT;
    let cut = text.find("\nsensors:").unwrap();
    let c = RigSetup::from_yaml_str(&text[..cut], "no-sensors.yaml", &[]).unwrap();
    assert_eq!(c.sensors, SensorsConfig::default());
    // Broken rules and unknown keys name the field.
    for (key, value, field) in [
        (
            "sensors.anti_alias.corner_fraction",
            "0.6",
            "sensors.anti_alias.corner_fraction",
        ),
        ("sensors.anti_alias.order", "0", "sensors.anti_alias.order"),
        (
            "sensors.accelerometers.adc.bits",
            "40",
            "sensors.accelerometers.adc.bits",
        ),
        (
            "sensors.accelerometers.noise.density",
            "-1",
            "sensors.accelerometers.noise.density",
        ),
        (
            "sensors.accelerometers.housing_resonance.frequency_hz",
            "13000",
            "sensors.accelerometers.housing_resonance.frequency_hz",
        ),
        ("sensors.probes.gap", "3e-3", "sensors.probes.gap"),
        ("sensors.kind", "perfect", "sensors.kind"),
    ] {
        let over = [(key.to_string(), value.to_string())];
        let msg = RigSetup::preset("defect", &over).unwrap_err().to_string();
        assert!(
            msg.contains(field) && msg.contains("preset defect"),
            "{key}: {msg}"
        );
    }
    let text = text.replace("  seed: 0", "  seed: 0\n  sed: 1");
    let msg = RigSetup::from_yaml_str(&text, "x.yaml", &[])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("sensors") && msg.contains("sed"), "{msg}");
}

/// Height of the line at `f` over the median of the spectrum within
/// ±40 Hz of it (leaving out ±3 Hz around the line).
fn line_over_background(s: &Spectrum, f: f64) -> f64 {
    s.line_over_background(f, 3.0, 40.0).expect("a background")
}

/// LP-rear housing, vertical: envelope spectrum after 0.2 s at 700 rad/s.
fn housing_envelope(defect: bool) -> (Spectrum, f64) {
    let mut config = RigSetup::preset("defect", &[]).unwrap();
    config.rig.defect.present = defect;
    let mut sim = Simulation::new(&config.rig);
    sim.advance(0.2).unwrap();
    let mut bank = config.sensor_bank().unwrap();
    let mut x = Vec::new();
    while x.len() < 16_384 {
        sim.step().unwrap();
        if let Some(f) = bank.sample(&sim) {
            x.push(f.accel[1][1]);
        }
    }
    let band = config
        .sensors
        .accelerometers
        .housing_resonance
        .envelope_band_hz();
    assert_eq!(band, (4_000.0, 6_000.0));
    let fi = GroundTruth::of(&sim).frequencies.inner_defect_hz;
    (
        envelope_spectrum(&x, bank.sample_rate_hz(), band).unwrap(),
        fi,
    )
}

#[test]
fn envelope_spectrum_shows_fi_for_the_faulty_rig_only() {
    let (faulty, fi) = housing_envelope(true);
    let (healthy, _) = housing_envelope(false);
    // fi = Nb·ro·(fH − fL)/(ri + ro) at 700 and 896 rad/s.
    let expect = 8.0 * 0.066 * (896.0 - 700.0) / (2.0 * PI) / 0.124;
    assert!((fi - expect).abs() < 1e-9, "{fi}");
    let top = largest_peaks(&faulty, 3, 3);
    assert!(
        top.iter().any(|(f, _)| (f - fi).abs() <= faulty.bin_hz),
        "fi = {fi:.1} Hz not among the strongest envelope lines {top:?}"
    );
    let (f_ratio, h_ratio) = (
        line_over_background(&faulty, fi),
        line_over_background(&healthy, fi),
    );
    eprintln!(
        "fi = {fi:.2} Hz: line/background faulty {f_ratio:.1}, healthy {h_ratio:.2}; top {top:?}"
    );
    assert!(f_ratio > 10.0, "faulty: line/background {f_ratio}");
    assert!(h_ratio < 4.0, "healthy: line/background {h_ratio}");
    assert!(faulty.amplitude_at(fi) > 50.0 * healthy.amplitude_at(fi));
}
