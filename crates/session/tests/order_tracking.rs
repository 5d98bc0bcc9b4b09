//! Varying speed (issue 15, item 5): over the shipped ±15 % run-up of 4 s
//! (`config/scenarios/runup_15pct.yaml`, preset `defect` at realism `lab`,
//! 595 → 805 rad/s) the defect's line fi sweeps 0.85·fi … 1.15·fi, so
//! the plain squared envelope spectrum in the fixed 4–6 kHz band spreads
//! it over far more than 20 bins; computed order tracking from the
//! keyphasors' pulses (`rotor_analysis::order`, the squared envelope of
//! the same band resampled by an angle) gives it back as one line within
//! one order bin of fi's order, 10 dB or more over its floor, on every
//! housing channel. The angle is that between the two shafts (HP minus
//! LP, from both keyphasors): the rollers pass the inner ring's defect
//! Nb·ro/(ri + ro) times a turn of it, whereas over the LP shaft alone the
//! order wanders with the HP speed's own fluctuation, amplified by
//! λ/(λ − 1) = 4.6 (printed, not held). The pulses are read from the
//! rig's keyphasor channels (`/rig/keyphasor`, with `lab`'s timing
//! jitter), checked against the instants the shafts' angles pass each
//! turn. Run with
//! `-- --nocapture` for the figures per channel (README "Varying speed").

use rotor_analysis::band::squared_envelope_spectrum;
use rotor_analysis::order::{
    order_tracked_envelope_spectrum, pulse_times, pulses_from_angles, ShaftAngle,
};
use rotor_analysis::procedure::{height_over_floor_db, FLOOR_EXCLUDE_HZ, FLOOR_SPAN_HZ};
use rotor_scenario::GroundTruth;

mod common;
use common::{ScenarioRig, HOUSING_CHANNELS as CHANNELS};

/// What a run of a scenario gives after `settle` seconds: the six housing
/// accelerometer signals, their rate and first sample's time, the LP and
/// HP keyphasors' pulse times, and the truth every 1 ms.
struct Run {
    signals: [Vec<f64>; 6],
    sample_rate_hz: f64,
    start_s: f64,
    pulses: [Vec<f64>; 2],
    truths: Vec<GroundTruth>,
    rollers: u32,
}

fn run(scenario: &str, settle: f64) -> Run {
    let ScenarioRig {
        setup,
        mut sim,
        mut runner,
        mut bank,
    } = ScenarioRig::load(scenario);
    let settle_steps = sim.steps_for(settle);
    let truth_every = sim.steps_for(0.001);
    let mut out = Run {
        signals: Default::default(),
        sample_rate_hz: bank.sample_rate_hz(),
        start_s: f64::NAN,
        pulses: Default::default(),
        truths: Vec::new(),
        rollers: setup.rig.bearing.rollers,
    };
    let (mut angles, mut angles_from) = ([Vec::new(), Vec::new()], f64::NAN);
    let mut keyphasor: [Vec<f64>; 2] = Default::default();
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
        let frame = bank.push(sim.last_step_start(), sim.rig());
        if sim.steps() <= settle_steps {
            continue;
        }
        if angles[0].is_empty() {
            angles_from = sim.time();
        }
        let k = sim.drive.at(sim.time());
        angles[0].push(k.lp.angle);
        angles[1].push(k.hp.angle);
        if sim.steps().is_multiple_of(truth_every) {
            out.truths.push(GroundTruth::of(&sim));
        }
        if let Some(frame) = frame {
            if out.signals[0].is_empty() {
                out.start_s = frame.time;
            }
            for (housing, axes) in frame.accel.iter().enumerate() {
                for (axis, v) in axes.iter().enumerate() {
                    out.signals[2 * housing + axis].push(*v);
                }
            }
            for (rotor, v) in frame.keyphasor.iter().enumerate() {
                keyphasor[rotor].push(*v);
            }
        }
    }
    // The pulses as a diagnosis method gets them: read from the keyphasor
    // channels (with `lab`'s timing jitter). They must be the shaft's own
    // turns to within that jitter.
    let rate = out.sample_rate_hz;
    out.pulses = keyphasor.map(|v| pulse_times(&v, rate, out.start_s, 0.5));
    let exact = angles.map(|a| pulses_from_angles(&a, angles_from, sim.dt()));
    for (read, exact) in out.pulses.iter().zip(&exact) {
        let first = exact.partition_point(|t| *t < read[0] - 1e-3);
        let worst = read
            .iter()
            .zip(&exact[first..])
            .map(|(r, e)| (r - e).abs())
            .fold(0.0, f64::max);
        assert!(
            read.len() > 100 && worst < 20e-6,
            "{} pulses, worst {worst} s",
            read.len()
        );
    }
    out
}

#[test]
fn order_tracking_gives_back_the_line_a_runup_spreads() {
    let r = run("runup_15pct", 1.0);
    let fs = r.sample_rate_hz;
    let duration = r.signals[0].len() as f64 / fs;
    assert!((duration - 4.0).abs() < 0.01, "{duration} s recorded");
    // fi where the slipping cage puts it at the start and the end of the
    // ramp: the plain spectrum's spread.
    let (first, last) = (r.truths[0], r.truths[r.truths.len() - 1]);
    let fi = |t: &GroundTruth| t.slipping_defect_lines.as_slice()[0];
    let bin_hz = fs / r.signals[0].len() as f64;
    let spread_bins = (fi(&last) - fi(&first)) / bin_hz;
    eprintln!(
        "fi {:.2} → {:.2} Hz: over {spread_bins:.0} bins of {bin_hz:.3} Hz",
        fi(&first),
        fi(&last)
    );
    assert!(spread_bins > 20.0, "fi spreads over {spread_bins:.1} bins");
    // fi's order as the model's kinematics make it, random slip and all:
    // the rollers that pass the inner ring's defect, Nb·|Δ(φ1 − θc)|, over
    // the turns of the reference angle, from the truth's angles (1 ms
    // apart, well under a turn of any of them).
    let turns = |angle: &dyn Fn(&GroundTruth) -> f64| {
        let tau = std::f64::consts::TAU;
        let mut turns = 0.0;
        for w in r.truths.windows(2) {
            // The step wrapped to (−π, π]: either way round.
            turns += ((angle(&w[1]) - angle(&w[0]) + 0.5 * tau).rem_euclid(tau) - 0.5 * tau) / tau;
        }
        turns.abs()
    };
    let passes = r.rollers as f64 * turns(&|t| t.lp_angle - t.cage_angle);
    let lp = ShaftAngle::from_pulses(&r.pulses[0]).unwrap();
    let hp = ShaftAngle::from_pulses(&r.pulses[1]).unwrap();
    let between = ShaftAngle::difference(&hp, &lp).unwrap();
    let mean = |rate: &dyn Fn(&GroundTruth) -> f64| {
        r.truths.iter().map(rate).sum::<f64>() / r.truths.len() as f64
    };
    // Each reference: its angle, fi's order over it, its mean rate (Hz).
    let references = [
        (
            "LP",
            &lp,
            passes / turns(&|t| t.lp_angle),
            mean(&|t| t.frequencies.lp_hz),
        ),
        (
            "HP − LP",
            &between,
            passes / turns(&|t| t.hp_angle - t.lp_angle),
            mean(&|t| t.frequencies.hp_hz - t.frequencies.lp_hz),
        ),
    ];
    for (name, x) in CHANNELS.iter().zip(&r.signals) {
        let band = (4_000.0, 6_000.0);
        let plain = squared_envelope_spectrum(x, fs, band).unwrap();
        let plain_db = height_over_floor_db(&plain, 0.5 * (fi(&first) + fi(&last))).unwrap();
        eprintln!("{name}: plain, at the mean fi: {plain_db:.1} dB");
        for (reference, angle, order, mean_hz) in &references {
            // 128 samples a turn: 128 × 26.6 Hz (the slowest turn, of HP −
            // LP) is above the band's envelope rate, 4 kHz: nothing aliases.
            let tracked =
                order_tracked_envelope_spectrum(x, fs, r.start_s, angle, band, 128).unwrap();
            // The floor as the plain procedure's (1 … 10 Hz from the line),
            // in orders of the reference's mean rate.
            let (exclude, span) = (FLOOR_EXCLUDE_HZ / mean_hz, FLOOR_SPAN_HZ / mean_hz);
            let peak = (1..tracked.amplitude.len())
                .filter(|&i| (tracked.freqs_hz[i] - order).abs() < 0.05 * order)
                .max_by(|&i, &j| tracked.amplitude[i].total_cmp(&tracked.amplitude[j]))
                .unwrap();
            let peak_order = tracked.freqs_hz[peak];
            let height = tracked
                .line_over_background(peak_order, exclude, span)
                .map(|h| 20.0 * h.log10())
                .unwrap();
            let off_bins = (peak_order - order) / tracked.bin_hz;
            eprintln!(
                "  order-tracked over {reference}: fi at order {order:.4}, peak at {peak_order:.4} ({off_bins:+.2} bins of {:.5}), {height:.1} dB over its floor",
                tracked.bin_hz
            );
            if *reference == "HP − LP" {
                assert!(
                    off_bins.abs() <= 1.0,
                    "{name}: {off_bins:.2} order bins off"
                );
                assert!(height >= 10.0, "{name}: {height:.1} dB");
            }
        }
    }
}
