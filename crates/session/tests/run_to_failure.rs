//! Run to failure (issue 15, item 7): the shipped scenario
//! `config/scenarios/run_to_failure.yaml` (preset `defect` at realism
//! `lab`, 700 rad/s, 200 h of life in 40 snapshots of 0.5 s) shows the
//! three phases of the IMS and FEMTO/PRONOSTIA run-to-failure sets in the
//! housing accelerometers' RMS and kurtosis: the medians of each phase
//! (stable, onset, accelerating, by the truth's life) rise in that order,
//! and the change point of either series (a constant, then a straight
//! line, on the logarithm, split where they fit best) lies
//! within a snapshot of the first snapshot after the truth's onset. The
//! truth's remaining useful life falls to 0 at the last snapshot.
//!
//! The surfaces roughen with the wear (PHYSICS.md §3, "Run to failure"):
//! the truth's roughness ρ is 1 to onset, never falls and reaches the
//! scenario's `roughness` at failure. Against the truth: the same life
//! played again with the surfaces kept as new (same seeds, so the same
//! plant and the same draws) differs from the shipped one by the
//! roughness's part of the bearing noise only, (ρ − 1)·σ·|F|/1 kN through
//! the path, so the difference's RMS over the RMS of the contact load |F|
//! is (ρ − 1) times one constant for every snapshot, and nothing while
//! ρ = 1; the floor between the spall's impacts (the median of the 6–10 kHz
//! squared envelope) stands above the smooth life's at the end. Run with
//! `-- --nocapture` for the series.

use rotor_analysis::band::BandAnalyzer;
use rotor_scenario::{Action, LifeTruth, Scenario, ScenarioRunner};

mod common;
use common::ScenarioRig;

/// Seconds of rig time per snapshot, and the first part of each left
/// out (it lets the change of defect ring out).
const SNAPSHOT_S: f64 = 0.5;
const SKIP_S: f64 = 0.1;
/// The broadband band, Hz: above the lab's flow-noise corner (3 kHz) and
/// its mode (3.2 kHz), below the anti-alias filter.
const BAND_HZ: (f64, f64) = (6_000.0, 10_000.0);

/// One snapshot of the LP-rear housing's y accelerometer (the last 0.4 s)
/// and the contact load's RMS over the same steps, with the truth's life.
struct Snapshot {
    signal: Vec<f64>,
    load_rms: f64,
    life: LifeTruth,
}

fn moments(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let m2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m4 = x.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
    (m2.sqrt(), m4 / (m2 * m2))
}

/// The shipped life, with the surfaces kept as new if `smooth`.
fn play(smooth: bool) -> (Vec<Snapshot>, f64) {
    let ScenarioRig {
        setup: _,
        mut sim,
        runner,
        mut bank,
    } = ScenarioRig::load("run_to_failure");
    let runner = if smooth {
        let mut scenario = Scenario::load("run_to_failure").unwrap();
        for e in &mut scenario.events {
            if let Action::Degradation(d) = &mut e.action {
                d.roughness = 1.0;
            }
        }
        ScenarioRunner::new(&scenario, &sim).unwrap()
    } else {
        runner
    };
    let mut runner = runner;
    let snapshot_steps = sim.steps_for(SNAPSHOT_S);
    let skip_steps = sim.steps_for(SKIP_S);
    let mut out = Vec::new();
    let (mut signal, mut load2, mut loads) = (Vec::new(), 0.0, 0u64);
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
        let obs = sim.last_step_start();
        let frame = bank.push(obs, sim.rig());
        let into = (sim.steps() - 1) % snapshot_steps;
        if into >= skip_steps {
            let f = obs.forces.bearing;
            load2 += f.fx * f.fx + f.fy * f.fy;
            loads += 1;
            if let Some(f) = frame {
                signal.push(f.accel[1][1]);
            }
        }
        if into == snapshot_steps - 1 {
            out.push(Snapshot {
                signal: std::mem::take(&mut signal),
                load_rms: (load2 / loads as f64).sqrt(),
                life: runner.life(&sim).unwrap(),
            });
            (load2, loads) = (0.0, 0);
        }
    }
    (out, bank.sample_rate_hz())
}

/// The change point of `x` as a stable stretch followed by a trend: the
/// k (the trend's first index) whose constant fit of x[..k] and straight
/// line fit of x[k..] leave the least squared deviation.
fn change_point(x: &[f64]) -> usize {
    let constant = |s: &[f64]| {
        let m = s.iter().sum::<f64>() / s.len() as f64;
        s.iter().map(|v| (v - m).powi(2)).sum::<f64>()
    };
    let line = |s: &[f64]| {
        let n = s.len() as f64;
        let (mt, mx) = ((n - 1.0) / 2.0, s.iter().sum::<f64>() / n);
        let (mut stt, mut stx) = (0.0, 0.0);
        for (t, v) in s.iter().enumerate() {
            stt += (t as f64 - mt).powi(2);
            stx += (t as f64 - mt) * (v - mx);
        }
        let slope = stx / stt;
        s.iter()
            .enumerate()
            .map(|(t, v)| (v - mx - slope * (t as f64 - mt)).powi(2))
            .sum::<f64>()
    };
    let cost = |k: usize| constant(&x[..k]) + line(&x[k..]);
    (2..x.len() - 2)
        .min_by(|&a, &b| cost(a).total_cmp(&cost(b)))
        .unwrap()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The floor of `x` in `band` between the spall's impacts: the median
/// over time of its squared envelope there, (m/s²)². The impacts ring for
/// a small part of each period, so the median sees the stationary noise
/// between them; for Gaussian noise of variance σ² in the band the
/// squared envelope is exponential, its median ln 2·σ².
fn floor_between_impacts(x: &[f64], fs: f64, band: (f64, f64)) -> f64 {
    let (z, _) = BandAnalyzer::new(x, fs)
        .unwrap()
        .complex_envelope(band)
        .unwrap();
    median(z.iter().map(|c| c.norm_sqr()).collect())
}

#[test]
fn rms_and_kurtosis_show_the_three_phases_and_the_roughness_adds_its_broadband_noise() {
    let (snaps, fs) = play(false);
    assert_eq!(snaps.len(), 40);
    let life = snaps[0].life;
    let total = life.life_s + life.remaining_useful_life_s;
    assert_eq!(snaps[39].life.remaining_useful_life_s, 0.0);
    assert!((total - 200.0 * 3600.0).abs() < 1e-6);
    let first_faulty = snaps
        .iter()
        .position(|s| s.life.life_s > s.life.onset_life_s)
        .unwrap();
    // Phases by the truth's life: stable before onset, onset up to 80 %
    // of the life (the scenario's `acceleration`), accelerating after.
    let phase = |s: &Snapshot| {
        if s.life.life_s <= s.life.onset_life_s {
            0
        } else if s.life.life_s <= 0.8 * total {
            1
        } else {
            2
        }
    };
    // The truth's roughness: as new to onset, never smoother, the
    // scenario's 10 at failure.
    assert!(snaps[..first_faulty]
        .iter()
        .all(|s| s.life.roughness == 1.0));
    assert!(snaps
        .windows(2)
        .all(|w| w[1].life.roughness >= w[0].life.roughness));
    assert!((snaps[39].life.roughness - 10.0).abs() < 1e-9);

    let (smooth, _) = play(true);
    struct Stats {
        rms: f64,
        kurtosis: f64,
        /// The floor between impacts of the life, of the life kept
        /// smooth, of their difference.
        power: [f64; 3],
        /// RMS of the difference over the contact load's.
        rough_per_load: f64,
    }
    let stats: Vec<Stats> = snaps
        .iter()
        .zip(&smooth)
        .map(|(s, new)| {
            let (rms, kurtosis) = moments(&s.signal);
            let difference: Vec<f64> = s
                .signal
                .iter()
                .zip(&new.signal)
                .map(|(a, b)| a - b)
                .collect();
            let power = [&s.signal, &new.signal, &difference]
                .map(|x| floor_between_impacts(x, fs, BAND_HZ));
            Stats {
                rms,
                kurtosis,
                power,
                rough_per_load: moments(&difference).0 / s.load_rms,
            }
        })
        .collect();
    for (i, (s, v)) in snaps.iter().zip(&stats).enumerate() {
        eprintln!(
            "snapshot {i:2}: life {:6.1} h, RUL {:6.1} h, phase {}, roughness {:5.2}, RMS {:.4} m/s², kurtosis {:.2}, 6-10 kHz floor {:.3e} (m/s²)² (kept smooth {:.3e}, roughness's part {:.3e}), rough part / load {:.3e} (m/s²)/N",
            s.life.life_s / 3600.0,
            s.life.remaining_useful_life_s / 3600.0,
            phase(s),
            s.life.roughness,
            v.rms,
            v.kurtosis,
            v.power[0],
            v.power[1],
            v.power[2],
            v.rough_per_load
        );
    }
    for (name, value) in [
        ("RMS", (|s: &Stats| s.rms) as fn(&Stats) -> f64),
        ("kurtosis", |s: &Stats| s.kurtosis),
    ] {
        let medians: Vec<f64> = (0..3)
            .map(|p| {
                median(
                    snaps
                        .iter()
                        .zip(&stats)
                        .filter(|(s, _)| phase(s) == p)
                        .map(|(_, v)| value(v))
                        .collect(),
                )
            })
            .collect();
        let logs: Vec<f64> = stats.iter().map(|s| value(s).ln()).collect();
        let k = change_point(&logs);
        eprintln!(
            "{name}: phase medians {medians:.4?}; change point at snapshot {k}, the first after onset {first_faulty}"
        );
        assert!(
            medians[0] < medians[1] && medians[1] < medians[2],
            "{name}: {medians:?}"
        );
        assert!(
            k.abs_diff(first_faulty) <= 1,
            "{name}: change point {k}, onset {first_faulty}"
        );
    }
    // Against the truth: no part while ρ = 1 (the two lives identical to
    // the bit); where ρ − 1 ≥ 0.2 the roughness's part over the load is
    // (ρ − 1) times one constant (its least-squares value over those
    // snapshots), each within 15 %: 0.4 s of noise through the lab's
    // 3.2 kHz mode (bandwidth 2ζf = 320 Hz) has some 250 degrees of
    // freedom, so each RMS scatters by 1/√(2·250) = 4.5 %, and 15 % is
    // three of those.
    let last = &stats[39];
    let fitted: Vec<(f64, f64)> = snaps
        .iter()
        .zip(&stats)
        .map(|(s, v)| (s.life.roughness - 1.0, v.rough_per_load))
        .filter(|(excess, _)| *excess >= 0.2)
        .collect();
    let scale = fitted.iter().map(|(e, p)| e * p).sum::<f64>()
        / fitted.iter().map(|(e, _)| e * e).sum::<f64>();
    let mut worst: f64 = 0.0;
    for (i, (s, v)) in snaps.iter().zip(&stats).enumerate() {
        let excess = s.life.roughness - 1.0;
        if excess == 0.0 {
            assert!(v.power[0] == v.power[1], "snapshot {i}: {:?}", v.power);
        } else if excess >= 0.2 {
            let part = v.rough_per_load / (excess * scale);
            assert!((part - 1.0).abs() < 0.15, "snapshot {i}: part {part}");
            worst = worst.max((part - 1.0).abs());
        }
    }
    eprintln!(
        "the roughness's part over the load: (rho - 1) x {scale:.3e} (m/s²)/N within {:.1} %",
        100.0 * worst
    );
    // The floor between the impacts rises with it: at failure over the
    // life kept smooth (printed: how much the spall leaves to the
    // roughness at `lab`).
    let rise_db = |v: &Stats| 10.0 * (v.power[0] / v.power[1]).log10();
    eprintln!(
        "the roughness raises the 6-10 kHz floor between impacts by {:.2} dB at failure (rho {:.2}), {:.2} dB at snapshot 36 (rho {:.2}); the spall raised it by {:.1} dB over the stable median",
        rise_db(last),
        snaps[39].life.roughness,
        rise_db(&stats[36]),
        snaps[36].life.roughness,
        10.0 * (last.power[1] / median(stats[..first_faulty].iter().map(|v| v.power[0]).collect())).log10()
    );
    assert!(rise_db(last) > 0.0 && rise_db(&stats[36]) > 0.0);
}
