//! Run to failure (issue 15, item 7): the shipped scenario
//! `config/scenarios/run_to_failure.yaml` (preset `defect` at realism
//! `lab`, 700 rad/s, 200 h of life in 40 snapshots of 0.5 s) shows the
//! three phases of the IMS and FEMTO/PRONOSTIA run-to-failure sets in the
//! housing accelerometers' RMS and kurtosis: the medians of each phase
//! (stable, onset, accelerating, by the truth's life) rise in that order,
//! and the change point of either series (a constant, then a straight
//! line, on the logarithm, split where they fit best) lies
//! within a snapshot of the first snapshot after the truth's onset. The
//! truth's remaining useful life falls to 0 at the last snapshot. Run with
//! `-- --nocapture` for the series.

use rotor_scenario::LifeTruth;

mod common;
use common::ScenarioRig;

/// Per snapshot: the RMS and kurtosis of the LP-rear housing's y
/// accelerometer over the snapshot's last 0.4 s (the first 0.1 s lets the
/// change of defect ring out), and the truth's life.
struct Snapshot {
    rms: f64,
    kurtosis: f64,
    life: LifeTruth,
}

fn moments(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let m2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let m4 = x.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n;
    (m2.sqrt(), m4 / (m2 * m2))
}

fn play() -> Vec<Snapshot> {
    let ScenarioRig {
        setup: _,
        mut sim,
        mut runner,
        mut bank,
    } = ScenarioRig::load("run_to_failure");
    let snapshot_steps = sim.steps_for(0.5);
    let skip_steps = sim.steps_for(0.1);
    let mut out = Vec::new();
    let mut record = Vec::new();
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
        let frame = bank.push(sim.last_step_start(), sim.rig());
        let into = (sim.steps() - 1) % snapshot_steps;
        if let Some(f) = frame.filter(|_| into >= skip_steps) {
            record.push(f.accel[1][1]);
        }
        if into == snapshot_steps - 1 {
            let (rms, kurtosis) = moments(&record);
            record.clear();
            out.push(Snapshot {
                rms,
                kurtosis,
                life: runner.life(&sim).unwrap(),
            });
        }
    }
    out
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

#[test]
fn rms_and_kurtosis_show_the_stable_onset_and_accelerating_phases() {
    let snaps = play();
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
    for (i, s) in snaps.iter().enumerate() {
        eprintln!(
            "snapshot {i:2}: life {:6.1} h, RUL {:6.1} h, phase {}, RMS {:.4} m/s², kurtosis {:.2}",
            s.life.life_s / 3600.0,
            s.life.remaining_useful_life_s / 3600.0,
            phase(s),
            s.rms,
            s.kurtosis
        );
    }
    for (name, value) in [
        ("RMS", (|s: &Snapshot| s.rms) as fn(&Snapshot) -> f64),
        ("kurtosis", |s: &Snapshot| s.kurtosis),
    ] {
        let medians: Vec<f64> = (0..3)
            .map(|p| median(snaps.iter().filter(|s| phase(s) == p).map(value).collect()))
            .collect();
        let logs: Vec<f64> = snaps.iter().map(|s| value(s).ln()).collect();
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
}
