//! The keyphasors against the closed form of the shaft angle: pulse times
//! read back from the published samples (half-height crossings,
//! interpolated, averaged) at constant speed and during a ramp, the timing
//! jitter's statistics, and the other sets untouched by it.

mod common;

use std::f64::consts::TAU;

use common::preset_rig;
use rotor_measurement::acquisition::{Acquisition, Block};
use rotor_measurement::config::{AcquisitionConfig, SensorKind, SensorsConfig};
use rotor_measurement::sensors::keyphasor::PULSE_HALF_WIDTH_RAD;
use rotor_measurement::SensorSet;
use rotor_model::drive::{DriveState, Kinematics};
use rotor_model::rig::{DOF, STATE_LEN};
use rotor_model::sim::Observation;
use rotor_model::Rig;

const STEP_RATE: f64 = 51_200.0;
const FS: f64 = 25_600.0;
const RATIO: f64 = 1.3;

/// LP angle φ(t) = ω0·t + ½·α·t², its speed, and the HP's λ times both.
fn observation(t: f64, w0: f64, alpha: f64) -> Observation {
    let lp = Kinematics {
        angle: w0 * t + 0.5 * alpha * t * t,
        speed: w0 + alpha * t,
        accel: alpha,
    };
    let hp = Kinematics {
        angle: RATIO * lp.angle,
        speed: RATIO * lp.speed,
        accel: RATIO * alpha,
    };
    Observation {
        time: t,
        state: [0.0; STATE_LEN],
        accel: [0.0; DOF],
        forces: rotor_model::Forces::default(),
        drive: DriveState { lp, hp },
    }
}

/// Every block of `seconds` of the drive (ω0, α), keyphasor jitter
/// `jitter_s`, sensors of `kind`.
fn run(seconds: f64, w0: f64, alpha: f64, jitter_s: f64, kind: SensorKind) -> Vec<Block> {
    let config = preset_rig();
    let rig = Rig::new(&config);
    let mut sensors = SensorsConfig {
        kind,
        seed: 5,
        ..SensorsConfig::default()
    };
    sensors.keyphasor.timing_jitter_s = jitter_s;
    let acquisition = AcquisitionConfig {
        block_size: 256,
        ..AcquisitionConfig::default()
    };
    let mut acq = Acquisition::from_config(1.0 / STEP_RATE, &acquisition, &sensors, &config)
        .expect("acquisition");
    let mut blocks = Vec::new();
    for n in 0..(seconds * STEP_RATE) as u64 {
        let obs = observation(n as f64 / STEP_RATE, w0, alpha);
        acq.feed(&rig, &obs, &mut |b| blocks.push(b)).unwrap();
    }
    blocks
}

/// Channel `c` of the keyphasor blocks, in order.
fn keyphasor(blocks: &[Block], c: usize) -> Vec<f64> {
    blocks
        .iter()
        .filter(|b| b.set == SensorSet::KEYPHASOR)
        .flat_map(|b| b.channel(c).to_vec())
        .collect()
}

/// The pulse times of a keyphasor record `v` (sample k at k/FS): the
/// analysis' own reading (`rotor_analysis::order::pulse_times`), at the
/// triangle's half height.
fn pulse_times(v: &[f64]) -> Vec<f64> {
    rotor_analysis::order::pulse_times(v, FS, 0.0, 0.5)
}

/// Revolution n's instant of the closed form: ½·α·t² + ω0·t = 2πn.
fn closed_form(n: f64, w0: f64, alpha: f64) -> f64 {
    if alpha == 0.0 {
        TAU * n / w0
    } else {
        (-w0 + (w0 * w0 + 2.0 * alpha * TAU * n).sqrt()) / alpha
    }
}

/// Each measured pulse time against revolution n = round(ω-scaled time)'s
/// closed form; returns the errors (s). The pulse at t = 0 (revolution 0)
/// has no rising flank in the record, so the first one is revolution 1.
fn errors(times: &[f64], w0: f64, alpha: f64) -> Vec<f64> {
    times
        .iter()
        .enumerate()
        .map(|(i, t)| t - closed_form(i as f64 + 1.0, w0, alpha))
        .collect()
}

#[test]
fn pulses_sit_at_the_shaft_angle_closed_form_at_constant_speed() {
    // 700 rad/s for 1 s: 111 LP and 144 HP revolutions after t = 0. The
    // flanks are straight in time, so the crossings are exact to rounding.
    let blocks = run(1.0, 700.0, 0.0, 0.0, SensorKind::Realistic);
    for (c, w) in [(0, 700.0), (1, RATIO * 700.0)] {
        let times = pulse_times(&keyphasor(&blocks, c));
        let expected = (w * (blocks.len() / 3 * 256) as f64 / FS / TAU) as usize;
        assert!(
            times.len().abs_diff(expected) <= 1,
            "{} of {expected}",
            times.len()
        );
        let worst = errors(&times, w, 0.0)
            .iter()
            .fold(0.0_f64, |m, e| m.max(e.abs()));
        println!(
            "constant speed, channel {c}: {} pulses, largest error {worst:.2e} s",
            times.len()
        );
        assert!(worst < 1e-9, "channel {c}: {worst} s");
    }
}

#[test]
fn pulses_follow_the_angle_through_a_ramp() {
    // 600 → 1000 rad/s at 400 rad/s² over 1 s. The half-height crossings
    // sit at φ = 2πn ± W/2 (W the half-width); inverting the angle,
    // t(2πn + Δ) = tₙ + Δ/ω − α·Δ²/(2ω³) + O(Δ³) with an odd cubic term, so
    // their mean lands α·(W/2)²/(2ω³) before tₙ (at most
    // 400·0.125²/(2·600³) = 14.5 ns, at the start), to fourth order; the
    // linear interpolation over one sample adds at most α·Ts²/(8ω) ≈ 0.13 ns.
    let (w0, alpha) = (600.0, 400.0);
    let blocks = run(1.0, w0, alpha, 0.0, SensorKind::Ideal);
    for (c, scale) in [(0, 1.0), (1, RATIO)] {
        let times = pulse_times(&keyphasor(&blocks, c));
        assert!(times.len() > 100, "{}", times.len());
        let worst = errors(&times, scale * w0, scale * alpha)
            .iter()
            .fold(0.0_f64, |m, e| m.max(e.abs()));
        println!(
            "ramp, channel {c}: {} pulses, largest error {:.1} ns",
            times.len(),
            worst * 1e9
        );
        for (i, e) in errors(&times, scale * w0, scale * alpha).iter().enumerate() {
            let t = times[i];
            let w = scale * (w0 + alpha * t);
            let bias = scale * alpha * (PULSE_HALF_WIDTH_RAD / 2.0).powi(2) / (2.0 * w.powi(3));
            assert!(
                (e + bias).abs() < 0.2 * bias + 1e-9,
                "channel {c} pulse {i} at {t} s: error {e} s, bias {bias} s"
            );
        }
    }
}

#[test]
fn the_jitter_has_its_rms_zero_mean_and_moves_no_other_channel() {
    // σ = 3 µs at 700 rad/s for 2 s: 222 LP and 289 HP pulses; the mean
    // within 3σ/√N, the RMS within 12 % (its relative scatter is 1/√(2N),
    // 4.7 % for the LP channel).
    let sigma = 3e-6;
    let blocks = run(2.0, 700.0, 0.0, sigma, SensorKind::Realistic);
    let mut per_channel = Vec::new();
    for (c, w) in [(0, 700.0), (1, RATIO * 700.0)] {
        let e = errors(&pulse_times(&keyphasor(&blocks, c)), w, 0.0);
        let n = e.len() as f64;
        let mean = e.iter().sum::<f64>() / n;
        let rms = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        println!(
            "jitter, channel {c}: {n} pulses, mean {:.1} ns, rms {:.3} us (sigma 3 us)",
            mean * 1e9,
            rms * 1e6
        );
        assert!(
            mean.abs() < 3.0 * sigma / n.sqrt(),
            "channel {c}: mean {mean}"
        );
        assert!((rms / sigma - 1.0).abs() < 0.12, "channel {c}: rms {rms}");
        per_channel.push(e);
    }
    // The two rotors' jitters are independent streams.
    let n = per_channel[0].len().min(per_channel[1].len());
    let dot: f64 = (0..n).map(|i| per_channel[0][i] * per_channel[1][i]).sum();
    assert!((dot / (n as f64 * sigma * sigma)).abs() < 0.25, "{dot}");
    // The other sets are the same as without jitter, to the bit.
    let steady = run(2.0, 700.0, 0.0, 0.0, SensorKind::Realistic);
    let others = |b: &[Block]| -> Vec<Block> {
        b.iter()
            .filter(|b| b.set != SensorSet::KEYPHASOR)
            .cloned()
            .collect()
    };
    assert_eq!(others(&blocks), others(&steady));
    assert_ne!(keyphasor(&blocks, 0), keyphasor(&steady, 0));
}

#[test]
fn a_jitter_beyond_its_bound_is_refused_by_name() {
    let mut sensors = SensorsConfig::default();
    sensors.keyphasor.timing_jitter_s = 2e-4;
    let e = sensors.check(FS).unwrap_err();
    assert_eq!(e.field, "keyphasor.timing_jitter_s");
    sensors.keyphasor.timing_jitter_s = f64::NAN;
    assert!(sensors.check(FS).is_err());
    sensors.keyphasor.timing_jitter_s = 1e-4;
    assert!(sensors.check(FS).is_ok());
}
