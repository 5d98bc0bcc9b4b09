//! Amplitude–frequency curves of preset `defect` against the defect paper's
//! findings (PHYSICS.md §6 "open checks"), and against the linearised critical
//! speeds, and against long runs at fixed speeds. Run with `cargo test
//! --release`: each sweep is ~50 s of rig time.

use rotor_analysis::modes::{self, BearingTreatment, Whirl};
use rotor_analysis::peaks::{find_peaks, Peak};
use rotor_analysis::rms::orbit_rms;
use rotor_analysis::spectrum::{amplitude_spectrum, Window};
use rotor_model::config::RigConfig;
use rotor_model::sim::Simulation;
use rotor_model::{coord, Rig};
use rotor_session::sweep::{self, Direction, SweepPlan, SweepPoint};

const FROM: f64 = 550.0;
const TO: f64 = 900.0;

/// A main peak stands out by at least 30 % of the curve's largest amplitude.
const MAIN_PROMINENCE: f64 = 0.30;
/// A further (abnormal) peak by at least 2 % of it (the healthy curve's
/// ripple is below 0.3 %).
const FURTHER_PROMINENCE: f64 = 0.02;

fn config(healthy: bool, overrides: &[(&str, &str)]) -> RigConfig {
    let pairs: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let mut c = RigConfig::preset("defect", &pairs).unwrap();
    if healthy {
        c.defect.present = false;
    }
    c
}

fn up_sweep(c: &RigConfig, to: f64) -> Vec<SweepPoint> {
    sweep_dir(c, to, Direction::Up)
}

fn sweep_dir(c: &RigConfig, to: f64, direction: Direction) -> Vec<SweepPoint> {
    let plan = SweepPlan::new(FROM, to, 2.0);
    let points = sweep::run(c, &plan, direction, |_| {}).unwrap();
    let unsettled = points.iter().filter(|p| !p.settled).count();
    // The faulty rig's beating response leaves a few points unsettled (1 %
    // of the 800-point defect up+down sweep measured, 7 % with the fixed
    // windows before); a wholesale failure would not.
    assert!(
        unsettled * 10 <= points.len(),
        "{unsettled} of {} points unsettled",
        points.len()
    );
    points
}

/// Peaks of the LP amplitude with prominence above `fraction` of the maximum.
fn peaks(points: &[SweepPoint], fraction: f64) -> Vec<Peak> {
    let w: Vec<f64> = points.iter().map(|p| p.omega1).collect();
    let a: Vec<f64> = points.iter().map(|p| p.amp_lp).collect();
    let max = a.iter().cloned().fold(0.0, f64::max);
    find_peaks(&w, &a, fraction * max)
}

/// Which rotor's 1× line dominates the LP disc's x at this speed.
fn dominant_excitation(c: &RigConfig, omega1: f64) -> &'static str {
    let mut sim = Simulation::new(c);
    sim.drive.jump_to(0.0, omega1);
    sim.advance(1.0).unwrap();
    let n = 1 << 14;
    let x: Vec<f64> = (0..n)
        .map(|_| {
            sim.step().unwrap();
            sim.state()[coord::X1]
        })
        .collect();
    let s = amplitude_spectrum(&x, 1.0 / sim.dt(), Window::Hann).unwrap();
    let fl = omega1 / std::f64::consts::TAU;
    let fh = c.drive.speed_ratio * fl;
    if s.amplitude_at(fh) > s.amplitude_at(fl) {
        "hp"
    } else {
        "lp"
    }
}

/// RMS orbit amplitudes (LP, HP) at a fixed speed, from rest: 3 s to
/// settle (8.5 time constants of the slowest mode), then 1 s.
fn steady_amplitudes(c: &RigConfig, omega1: f64) -> (f64, f64) {
    let mut sim = Simulation::new(c);
    sim.drive.jump_to(0.0, omega1);
    sim.advance(3.0).unwrap();
    let n = sim.steps_for(1.0) as usize;
    let mut xy = [vec![], vec![], vec![], vec![]];
    for _ in 0..n {
        sim.step().unwrap();
        let s = sim.state();
        for (v, i) in xy
            .iter_mut()
            .zip([coord::X1, coord::Y1, coord::X2, coord::Y2])
        {
            v.push(s[i]);
        }
    }
    (
        orbit_rms(&xy[0], &xy[1]).unwrap(),
        orbit_rms(&xy[2], &xy[3]).unwrap(),
    )
}

#[test]
fn sweep_points_are_the_steady_state_away_from_the_jumps() {
    // Where the healthy rig has one steady state (up and down sweeps agree,
    // no jump near), a point of the continuation is that state: the
    // settling left no transient beyond the windows' tolerance.
    let c = config(true, &[]);
    let points = up_sweep(&c, TO);
    for w in [600.0, 700.0, 760.0, 880.0] {
        let p = points
            .iter()
            .min_by(|a, b| (a.omega1 - w).abs().total_cmp(&(b.omega1 - w).abs()))
            .unwrap();
        let (lp, hp) = steady_amplitudes(&c, p.omega1);
        for (sweep, steady) in [(p.amp_lp, lp), (p.amp_hp, hp)] {
            assert!(
                (sweep - steady).abs() <= 0.03 * steady,
                "{} rad/s: sweep {sweep:e} vs steady {steady:e}",
                p.omega1
            );
        }
    }
}

#[test]
fn a_resonance_flank_does_not_depend_on_the_time_at_each_speed() {
    // The steep rising flank of the healthy rig's LP resonance (up sweep,
    // 8–12 % per 2 rad/s, below the jump near 838 rad/s), where a speed
    // step leaves the largest transient: dwelling 2 s more at each speed
    // (about 6 time constants of the slowest mode; 6 s more changes it by
    // < 0.05 %) must not move the curve by more than what two windows that
    // agree to the tolerance can leave of a transient decaying by r = e^(−L/τ)
    // per window: tolerance·r/(1 − r) ≈ 1.4 × tolerance for L = 0.19 s,
    // τ = 0.35 s. Moving on after two windows whatever they say lags up to
    // 4.6 % below it (the former fixed 0.2 s windows: up to 2.5 % off).
    let c = config(true, &[]);
    let plan = SweepPlan::new(812.0, 832.0, 2.0);
    let slow = SweepPlan {
        settle: 2.0,
        ..plan
    };
    let fast = sweep::run(&c, &plan, Direction::Up, |_| {}).unwrap();
    let slow = sweep::run(&c, &slow, Direction::Up, |_| {}).unwrap();
    // From rest at 812 rad/s: both have forgotten the start after 4 points.
    for (f, s) in fast.iter().zip(&slow).skip(4) {
        for (a, b) in [(f.amp_lp, s.amp_lp), (f.amp_hp, s.amp_hp)] {
            assert!(
                (a - b).abs() <= 1.5 * plan.tolerance * b,
                "{} rad/s: {a:e} vs {b:e} with 2 s more",
                f.omega1
            );
        }
    }
}

#[test]
fn healthy_curve_has_two_main_peaks_one_per_rotor_at_the_critical_speeds() {
    let c = config(true, &[]);
    let points = up_sweep(&c, TO);
    let main = peaks(&points, MAIN_PROMINENCE);
    assert_eq!(main.len(), 2, "main peaks: {main:?}");
    // Nothing else stands out on the healthy curve.
    assert_eq!(peaks(&points, FURTHER_PROMINENCE).len(), 2);
    // The first is excited by the HP speed, the second by the LP speed.
    assert_eq!(dominant_excitation(&c, main[0].x), "hp");
    assert_eq!(dominant_excitation(&c, main[1].x), "lp");
    // Both sit near (hardening: a little above) the linearised forward
    // critical speeds of the same rig.
    let rig = Rig::new(&c);
    let speeds: Vec<f64> = (0..=140).map(|i| 500.0 + 3.0 * i as f64).collect();
    let table = modes::campbell(&rig, BearingTreatment::Static, &speeds).unwrap();
    let critical = modes::critical_speeds(&table, c.drive.speed_ratio);
    for (peak, excitation) in [(&main[0], "hp"), (&main[1], "lp")] {
        let nearest = critical
            .iter()
            .filter(|k| k.excitation == excitation && k.whirl == Whirl::Forward)
            .map(|k| k.lp_speed)
            .min_by(|a, b| (a - peak.x).abs().total_cmp(&(b - peak.x).abs()))
            .unwrap();
        assert!(
            (peak.x - nearest).abs() < 0.05 * nearest,
            "{excitation} peak at {} vs critical {nearest}",
            peak.x
        );
    }
}

#[test]
fn defect_adds_at_least_four_smaller_peaks() {
    let points = up_sweep(&config(false, &[]), TO);
    let main = peaks(&points, MAIN_PROMINENCE);
    assert_eq!(main.len(), 2, "{main:?}");
    let all = peaks(&points, FURTHER_PROMINENCE);
    let further: Vec<&Peak> = all
        .iter()
        .filter(|p| !main.iter().any(|m| m.index == p.index))
        .collect();
    assert!(further.len() >= 4, "further peaks: {further:?}");
    let smallest_main = main.iter().map(|m| m.value).fold(f64::INFINITY, f64::min);
    for p in &further {
        assert!(
            p.value < smallest_main,
            "{p:?} is not smaller than the main peaks"
        );
        // Below and between the main peaks (PHYSICS.md §6), or past the last.
        assert!(p.x < main[1].x || p.x > main[1].x + 20.0);
    }
    assert!(
        further.iter().any(|p| p.x < main[0].x),
        "none below the first main peak"
    );
    assert!(
        further.iter().any(|p| p.x > main[0].x && p.x < main[1].x),
        "none between the main peaks"
    );
}

/// The two most prominent peaks of the healthy up-sweep, by speed:
/// (speed, LP amplitude). (A changed rig may grow further peaks; the two
/// strongest are the resonances the trends speak of.)
fn main_peaks(overrides: &[(&str, &str)], to: f64) -> Vec<(f64, f64)> {
    let points = up_sweep(&config(true, overrides), to);
    let mut main = peaks(&points, MAIN_PROMINENCE);
    assert!(main.len() >= 2, "{overrides:?}: {main:?}");
    main.sort_by(|a, b| b.prominence.total_cmp(&a.prominence));
    main.truncate(2);
    main.sort_by(|a, b| a.x.total_cmp(&b.x));
    main.iter().map(|p| (p.x, p.value)).collect()
}

#[test]
fn more_support_damping_lowers_every_peak() {
    let base = main_peaks(&[], TO);
    let damped = main_peaks(
        &[
            ("supports.lp_front.damping", "1310"),
            ("supports.lp_rear.damping", "1310"),
            ("supports.hp_front.damping", "1310"),
        ],
        TO,
    );
    for (b, d) in base.iter().zip(&damped) {
        assert!(d.1 < 0.9 * b.1, "damped peak {d:?} vs {b:?}");
    }
}

#[test]
fn stiffer_supports_move_every_peak_up() {
    let base = main_peaks(&[], TO);
    let stiff = main_peaks(
        &[
            ("supports.lp_front.stiffness", "7.2e7"),
            ("supports.lp_rear.stiffness", "7.2e7"),
            ("supports.hp_front.stiffness", "7.2e7"),
        ],
        1000.0,
    );
    for (b, s) in base.iter().zip(&stiff) {
        assert!(s.0 > b.0 + 10.0, "stiff peak {s:?} vs {b:?}");
    }
}

#[test]
fn main_peaks_jump_between_up_and_down_sweeps() {
    // Hardening contact: the up sweep climbs further along each resonance
    // before it drops; the down sweep jumps up at a lower speed and lower
    // amplitude (the bistable region between them).
    let c = config(true, &[]);
    let up = peaks(&up_sweep(&c, TO), MAIN_PROMINENCE);
    let down = peaks(&sweep_dir(&c, TO, Direction::Down), MAIN_PROMINENCE);
    assert_eq!((up.len(), down.len()), (2, 2), "{up:?} {down:?}");
    for (u, d) in up.iter().zip(&down) {
        assert!(
            u.x > d.x,
            "up peak at {} not above down peak at {}",
            u.x,
            d.x
        );
        assert!(
            u.value > 1.1 * d.value,
            "up {} vs down {}",
            u.value,
            d.value
        );
    }
}

/// The largest abnormal peak of the faulty up-sweep: any peak below the
/// healthy rig's second resonance and more than 15 rad/s from both of its
/// resonances (`healthy`: their speeds).
fn largest_abnormal_peak(overrides: &[(&str, &str)], healthy: &[(f64, f64)]) -> f64 {
    let points = up_sweep(&config(false, overrides), TO);
    peaks(&points, FURTHER_PROMINENCE)
        .iter()
        .filter(|p| p.x < healthy[1].0 && healthy.iter().all(|h| (p.x - h.0).abs() > 15.0))
        .map(|p| p.value)
        .fold(0.0, f64::max)
}

#[test]
fn a_deeper_defect_raises_the_abnormal_peaks() {
    let healthy = main_peaks(&[], TO);
    let base = largest_abnormal_peak(&[], &healthy);
    let deeper = largest_abnormal_peak(&[("defect.depth", "30e-6")], &healthy);
    assert!(base > 0.0);
    assert!(deeper > 1.05 * base, "deeper {deeper:e} vs {base:e}");
}

#[test]
fn a_larger_clearance_moves_the_peaks_down() {
    let base = main_peaks(&[], TO);
    let loose = main_peaks(&[("bearing.clearance", "10e-6")], TO);
    for (b, l) in base.iter().zip(&loose) {
        assert!(l.0 < b.0, "loose peak {l:?} vs {b:?}");
    }
}
