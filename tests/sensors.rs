//! The sensor chains against oracles: the filters' closed-form responses
//! measured through the channels, decimation without aliasing, the ADC's
//! step and clipping, the noise density, reproducibility by seed, and the
//! envelope spectrum of the housing acceleration (fi for the faulty rig,
//! not for the healthy one).

use rotor_rig::analysis::envelope::envelope_spectrum;
use rotor_rig::analysis::peaks::largest_peaks;
use rotor_rig::analysis::spectrum::{Spectrum, SpectrumAnalyzer, Window};
use rotor_rig::config::RigConfig;
use rotor_rig::scenario::GroundTruth;
use rotor_rig::sensors::filter::butterworth_gain;
use rotor_rig::sensors::{
    AccelerometerChannel, AccelerometerConfig, Adc, AdcConfig, AntiAliasConfig, Channel,
    IdealChannel, ProbeChannel, ProbeConfig, SensorBank, SensorFrame, SensorKind, SensorsConfig,
    Timing, STANDARD_GRAVITY,
};
use rotor_rig::sim::{Observation, Simulation};
use std::f64::consts::PI;

const STEP_RATE: f64 = 51_200.0;
const FS: f64 = 25_600.0;

fn timing() -> Timing {
    Timing::new(1.0 / STEP_RATE, FS)
}

/// An accelerometer with every stage off: sensitivity only.
fn bare_accelerometer() -> AccelerometerConfig {
    let mut c = AccelerometerConfig::default();
    c.noise.enabled = false;
    c.high_pass.enabled = false;
    c.adc.enabled = false;
    c.housing_resonance.enabled = false;
    c
}

fn no_anti_alias() -> AntiAliasConfig {
    AntiAliasConfig {
        enabled: false,
        ..AntiAliasConfig::default()
    }
}

/// Push a sine of frequency `f` (at the step rate) for `warm_up + record`
/// output samples' worth of steps; the last `record` outputs.
fn outputs_for_sine(channel: &mut impl Channel, f: f64, warm_up: usize, record: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(record);
    let mut k = 0u64;
    while out.len() < record {
        k += 1;
        let x = (2.0 * PI * f * k as f64 / STEP_RATE).sin();
        if let Some(y) = channel.push(x) {
            if k as usize > 2 * warm_up {
                out.push(y);
            }
        }
    }
    out
}

/// Amplitude of the tone at `f` in `x` (sampled at `fs`), by projection on
/// sine and cosine; exact when the record holds whole periods.
fn tone_amplitude(x: &[f64], f: f64, fs: f64) -> f64 {
    let (mut c, mut s) = (0.0, 0.0);
    for (n, v) in x.iter().enumerate() {
        let ph = 2.0 * PI * f * n as f64 / fs;
        c += v * ph.cos();
        s += v * ph.sin();
    }
    2.0 * c.hypot(s) / x.len() as f64
}

/// Welch estimate (Hann, `seg` samples, no overlap) of the one-sided PSD,
/// averaged over the bins in `[lo, hi]` Hz.
fn mean_psd(x: &[f64], fs: f64, seg: usize, lo: f64, hi: f64) -> f64 {
    let mut an = SpectrumAnalyzer::new(seg, fs, Window::Hann).unwrap();
    let (mut sum, mut count) = (0.0, 0usize);
    for chunk in x.chunks_exact(seg) {
        let s = an.compute(chunk).unwrap();
        for (a, f) in s.amplitude.iter().zip(&s.freqs_hz) {
            if *f >= lo && *f <= hi {
                // Hann amplitude to PSD: A²·N/(3·fs) (equivalent noise
                // bandwidth 1.5 bins).
                sum += a * a * seg as f64 / (3.0 * fs);
                count += 1;
            }
        }
    }
    sum / count as f64
}

#[test]
fn anti_alias_gain_follows_the_butterworth_closed_form() {
    let aa = AntiAliasConfig::default();
    let corner = aa.corner_fraction * FS;
    assert_eq!(corner, 11_520.0);
    // In band, at the corner, and above the output Nyquist frequency
    // (12.8 kHz), where a tone at f comes out at its alias fs − f.
    for (f, alias) in [
        (1_000.0, 1_000.0),
        (8_000.0, 8_000.0),
        (corner, corner),
        (15_000.0, FS - 15_000.0),
        (20_000.0, FS - 20_000.0),
    ] {
        let mut ch = AccelerometerChannel::new(&bare_accelerometer(), &aa, timing(), 0, 0);
        let out = outputs_for_sine(&mut ch, f, 2_560, 25_600);
        let got = tone_amplitude(&out, alias, FS);
        let expect = butterworth_gain(aa.order, corner, f, STEP_RATE);
        assert!(
            (got / expect - 1.0).abs() < 0.01,
            "f = {f} Hz: gain {got:e}, closed form {expect:e}"
        );
        if f == corner {
            assert!((got - 0.5f64.sqrt()).abs() < 0.005, "{got}");
        }
    }
    // The stated stop band: 15 kHz (aliasing to 10.6 kHz) is more than
    // 40 dB down, 20 kHz more than 120 dB.
    assert!(butterworth_gain(12, corner, 15_000.0, STEP_RATE) < 1e-2);
    assert!(butterworth_gain(12, corner, 20_000.0, STEP_RATE) < 1e-6);
}

#[test]
fn decimation_without_the_filter_aliases_and_with_it_does_not() {
    let f = 15_000.0;
    let mut ideal = IdealChannel::new(timing());
    let folded = tone_amplitude(&outputs_for_sine(&mut ideal, f, 0, 25_600), FS - f, FS);
    assert!((folded - 1.0).abs() < 1e-9, "the ideal pick folds it whole");
    let mut plain =
        AccelerometerChannel::new(&bare_accelerometer(), &no_anti_alias(), timing(), 0, 0);
    let folded = tone_amplitude(&outputs_for_sine(&mut plain, f, 0, 25_600), FS - f, FS);
    assert!((folded - 1.0).abs() < 1e-9);
    let mut filtered = AccelerometerChannel::new(
        &bare_accelerometer(),
        &AntiAliasConfig::default(),
        timing(),
        0,
        0,
    );
    let out = outputs_for_sine(&mut filtered, f, 2_560, 25_600);
    let alias = tone_amplitude(&out, FS - f, FS);
    assert!(alias < 0.006, "alias at 10.6 kHz: {alias}");
}

#[test]
fn housing_resonance_and_iepe_high_pass_closed_forms() {
    let aa = no_anti_alias();
    let mut cfg = bare_accelerometer();
    cfg.housing_resonance.enabled = true;
    let r = cfg.housing_resonance;
    assert_eq!((r.frequency_hz, r.damping_ratio), (5_000.0, 0.03));
    let peak = (1.0 + 4.0 * r.damping_ratio.powi(2)).sqrt() / (2.0 * r.damping_ratio);
    let mut ch = AccelerometerChannel::new(&cfg, &aa, timing(), 0, 0);
    let got = tone_amplitude(
        &outputs_for_sine(&mut ch, 5_000.0, 2_560, 25_600),
        5_000.0,
        FS,
    );
    assert!((got / peak - 1.0).abs() < 1e-3, "{got} vs {peak}");
    // DC passes at unity.
    let mut ch = AccelerometerChannel::new(&cfg, &aa, timing(), 0, 0);
    for _ in 0..1000 {
        if let Some(y) = ch.push(3.0) {
            assert!((y - 3.0).abs() < 1e-9);
        }
    }

    let mut cfg = bare_accelerometer();
    cfg.high_pass.enabled = true;
    let fc = cfg.high_pass.corner_hz;
    assert_eq!(fc, 0.5);
    let mut ch = AccelerometerChannel::new(&cfg, &aa, timing(), 0, 0);
    // 4 s (two periods) after 4 s of settling (12 time constants).
    let got = tone_amplitude(&outputs_for_sine(&mut ch, fc, 102_400, 102_400), fc, FS);
    assert!((got - 0.5f64.sqrt()).abs() < 2e-3, "{got}");
    let mut ch = AccelerometerChannel::new(&cfg, &aa, timing(), 0, 0);
    let got = tone_amplitude(&outputs_for_sine(&mut ch, 100.0, 2_560, 25_600), 100.0, FS);
    let r = 100.0 / fc; // tan ratio ≈ frequency ratio this far below fs
    assert!((got - r / (1.0 + r * r).sqrt()).abs() < 1e-4, "{got}");
}

#[test]
fn adc_step_is_range_over_two_to_the_bits_and_it_clips() {
    let default = Adc::new(&AccelerometerConfig::default().adc);
    assert_eq!(default.lsb(), 10.0 / 2f64.powi(24));

    let mut cfg = bare_accelerometer();
    cfg.adc = AdcConfig {
        enabled: true,
        bits: 8,
        range_v: 5.0,
    };
    let sens = cfg.sensitivity;
    assert!((sens - 0.1 / STANDARD_GRAVITY).abs() < 1e-18);
    let lsb = 10.0 / 256.0;
    let mut ch = AccelerometerChannel::new(&cfg, &no_anti_alias(), timing(), 0, 0);
    // A slow ramp over ±4.5 V: every output is a whole number of steps,
    // within half a step of the input.
    let n = 20_000;
    for k in 0..n {
        let volts = -4.5 + 9.0 * k as f64 / n as f64;
        if let Some(y) = ch.push(volts / sens) {
            let code = y * sens / lsb;
            assert!((code - code.round()).abs() < 1e-9, "{code}");
            assert!((y * sens - volts).abs() <= 0.5 * lsb + 1e-12);
        }
    }
    assert_eq!(ch.clipped(), 0);
    // Past the range the code saturates at the ends: 127 and −128 steps.
    let high = (0..2).find_map(|_| ch.push(7.0 / sens)).unwrap();
    let low = (0..2).find_map(|_| ch.push(-7.0 / sens)).unwrap();
    assert!((high * sens - 127.0 * lsb).abs() < 1e-12, "{high}");
    assert!((low * sens + 128.0 * lsb).abs() < 1e-12, "{low}");
    assert_eq!(ch.clipped(), 2);
}

#[test]
fn probe_reads_gap_plus_displacement_and_clips_to_its_range() {
    let mut cfg = ProbeConfig::default();
    cfg.noise.enabled = false;
    let mut ch = ProbeChannel::new(&cfg, &AntiAliasConfig::default(), timing(), 0, 6);
    let y = (0..2).find_map(|_| ch.push(10e-6)).unwrap();
    assert!((y - (1.25e-3 + 10e-6)).abs() < 1e-15, "{y}");
    let mut ch = ProbeChannel::new(&cfg, &no_anti_alias(), timing(), 0, 6);
    let far = (0..2).find_map(|_| ch.push(5e-3)).unwrap();
    let near = (0..2).find_map(|_| ch.push(-5e-3)).unwrap();
    assert_eq!((far, near), (cfg.max_gap, cfg.min_gap));
    assert_eq!(ch.clipped(), 2);
}

#[test]
fn noise_psd_matches_the_configured_density() {
    // Noise only (no input): the output's one-sided PSD over the pass band
    // must be the configured density squared, within 10 % (it is well
    // within 2 % with 128 segments of 1024 samples).
    let acc = AccelerometerConfig::default();
    let density = acc.noise.density;
    assert!((density - 5e-6 * STANDARD_GRAVITY).abs() < 1e-18);
    let mut ch = AccelerometerChannel::new(&acc, &AntiAliasConfig::default(), timing(), 3, 0);
    let x: Vec<f64> = (0..2 * 131_072).filter_map(|_| ch.push(0.0)).collect();
    let psd = mean_psd(&x, FS, 1024, 100.0, 9_000.0);
    let ratio = psd / (density * density);
    eprintln!("accelerometer noise PSD / density² = {ratio:.4}");
    assert!(
        (ratio - 1.0).abs() < 0.1,
        "accelerometer PSD / ρ² = {ratio}"
    );
    assert!(
        (ratio - 1.0).abs() < 0.03,
        "accelerometer PSD / ρ² = {ratio}"
    );

    let probe = ProbeConfig::default();
    let density = probe.noise.density;
    let mut ch = ProbeChannel::new(&probe, &AntiAliasConfig::default(), timing(), 3, 6);
    let x: Vec<f64> = (0..2 * 131_072).filter_map(|_| ch.push(0.0)).collect();
    let ratio = mean_psd(&x, FS, 1024, 100.0, 9_000.0) / (density * density);
    eprintln!("probe noise PSD / density² = {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.03, "probe PSD / ρ² = {ratio}");

    // Switched off, nothing is left but the quantization of zero.
    let mut quiet = acc;
    quiet.noise.enabled = false;
    let mut ch = AccelerometerChannel::new(&quiet, &AntiAliasConfig::default(), timing(), 3, 0);
    assert!((0..10_000).filter_map(|_| ch.push(0.0)).all(|y| y == 0.0));
}

/// Observations of the faulty preset for `steps` steps after 0.05 s.
fn observations(steps: usize) -> (Simulation, Vec<Observation>) {
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    sim.advance(0.05).unwrap();
    let obs = (0..steps)
        .map(|_| {
            sim.step().unwrap();
            sim.observe()
        })
        .collect();
    (sim, obs)
}

fn frames(config: &RigConfig, sim: &Simulation, obs: &[Observation]) -> Vec<SensorFrame> {
    let mut bank = SensorBank::new(config).unwrap();
    obs.iter().filter_map(|o| bank.push(o, &sim.rig)).collect()
}

#[test]
fn runs_are_reproducible_by_seed() {
    let (sim, obs) = observations(2_048);
    let with = |seed: u64, noise: bool| {
        let mut c = sim.rig.config.clone();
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
    // Every channel has its own stream: two channels of one seed fed the
    // same values differ, and a channel's noise does not depend on the
    // others.
    let acc = AccelerometerConfig::default();
    let aa = AntiAliasConfig::default();
    let run = |stream: u64| -> Vec<f64> {
        let mut ch = AccelerometerChannel::new(&acc, &aa, timing(), 7, stream);
        (0..512).filter_map(|_| ch.push(0.0)).collect()
    };
    assert_ne!(run(0), run(1));
    let noise_only = |frames: &[SensorFrame], quiet: &[SensorFrame]| -> Vec<f64> {
        frames
            .iter()
            .zip(quiet)
            .map(|(f, q)| f.accel[0][0] - q.accel[0][0])
            .collect()
    };
    let mut one = sim.rig.config.clone();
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
    let (sim, obs) = observations(64);
    let mut config = sim.rig.config.clone();
    config.sensors.kind = SensorKind::Ideal;
    let f = frames(&config, &sim, &obs);
    assert_eq!(f.len(), 32);
    for (n, frame) in f.iter().enumerate() {
        let o = &obs[2 * n + 1];
        assert_eq!(frame.time, o.time);
        // Frames fall on the output grid n/fs (the run started on it).
        let k = frame.time * FS;
        assert!((k - k.round()).abs() < 1e-6, "{}", frame.time);
        let (ax, ay) = sim.rig.supports[1].point.of(&o.accel);
        let (x, y) = sim.rig.supports[2].point.of(&o.state[..8]);
        assert_eq!(frame.accel[1], [ax, ay]);
        assert_eq!(frame.probe[2], [x, y]);
    }
    // The realistic bank reads the same quantities, with its gap.
    let real = frames(&sim.rig.config, &sim, &obs);
    let gap = sim.rig.config.sensors.probes.gap;
    assert!((real[20].probe[0][1] - gap - f[20].probe[0][1]).abs() < 1e-6);
}

#[test]
fn sensors_section_defaults_and_rules() {
    // The shipped files spell out the defaults; preset sfd's rattling
    // bearing (peaks near 160 g) takes 10 mV/g accelerometers instead.
    let c = RigConfig::preset("defect", &[]).unwrap();
    assert_eq!(c.sensors, SensorsConfig::default());
    let mut c = RigConfig::preset("sfd", &[]).unwrap();
    assert_eq!(
        c.sensors.accelerometers.sensitivity,
        0.01 / STANDARD_GRAVITY
    );
    c.sensors.accelerometers.sensitivity = 0.1 / STANDARD_GRAVITY;
    assert_eq!(c.sensors, SensorsConfig::default());
    // A file without the section loads with them.
    let text = rotor_rig::config::BUILTIN_DEFECT;
    let cut = text.find("\nsensors:").unwrap();
    let c = RigConfig::from_yaml_str(&text[..cut], "no-sensors.yaml", &[]).unwrap();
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
        let msg = RigConfig::preset("defect", &over).unwrap_err().to_string();
        assert!(
            msg.contains(field) && msg.contains("preset defect"),
            "{key}: {msg}"
        );
    }
    let text = text.replace("  seed: 0", "  seed: 0\n  sed: 1");
    let msg = RigConfig::from_yaml_str(&text, "x.yaml", &[])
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
    let mut config = RigConfig::preset("defect", &[]).unwrap();
    config.defect.present = defect;
    let mut sim = Simulation::new(&config);
    sim.advance(0.2).unwrap();
    let mut bank = SensorBank::new(&config).unwrap();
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
