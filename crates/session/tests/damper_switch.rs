//! Issue 8: squeeze film dampers switched on live at any orbit, against the
//! SFD-on continuation (PHYSICS.md §8.2). Run with `cargo test --release`.

use rotor_analysis::peaks::find_peaks;
use rotor_analysis::rms::OrbitSums;
use rotor_model::command::Command;
use rotor_model::config::RigConfig;
use rotor_model::coord;
use rotor_model::sim::Simulation;
use rotor_session::step_loop::StepLoop;
use rotor_session::sweep::{self, Direction, SweepPlan, SweepPoint};
use std::convert::Infallible;

/// The damper sets switched on: each alone, then all three.
const SETS: [[bool; 3]; 4] = [
    [true, false, false],
    [false, true, false],
    [false, false, true],
    [true, true, true],
];

fn sfd(dampers: [bool; 3]) -> RigConfig {
    let mut c = RigConfig::preset("sfd", &[]).unwrap();
    for (p, on) in c.dampers.by_support_mut().zip(dampers) {
        p.enabled = on;
    }
    c
}

fn curve(c: &RigConfig, direction: Direction) -> Vec<SweepPoint> {
    let plan = SweepPlan::new(150.0, 700.0, 5.0);
    sweep::run(c, &plan, direction, |_| {}).unwrap()
}

/// The LP disc's RMS orbit radius over the next `seconds` of `steps`.
fn lp_amplitude(steps: &mut StepLoop, seconds: f64) -> f64 {
    let n = steps.sim().steps_for(seconds);
    let mut sums = OrbitSums::about((0.0, 0.0));
    steps
        .run(n, |_, instant| {
            sums.add(instant.state[coord::X1], instant.state[coord::Y1]);
            Ok::<(), Infallible>(())
        })
        .unwrap();
    sums.rms().unwrap()
}

fn at(points: &[SweepPoint], omega: f64) -> f64 {
    points
        .iter()
        .find(|p| (p.omega1 - omega).abs() < 1e-9)
        .map(|p| p.amp_lp)
        .unwrap()
}

#[test]
fn dampers_switched_on_at_each_run_up_peak_settle_onto_the_damped_curve() {
    let off = curve(&sfd([false; 3]), Direction::Up);
    let w: Vec<f64> = off.iter().map(|p| p.omega1).collect();
    let a: Vec<f64> = off.iter().map(|p| p.amp_lp).collect();
    let max = a.iter().cloned().fold(0.0, f64::max);
    let peaks: Vec<f64> = find_peaks(&w, &a, 0.2 * max).iter().map(|p| p.x).collect();
    println!("run-up peaks (dampers off): {peaks:?}");
    assert_eq!(peaks.len(), 4, "{peaks:?}");
    for set in SETS {
        let c = sfd(set);
        let (up, down) = std::thread::scope(|scope| {
            let up = scope.spawn(|| curve(&c, Direction::Up));
            let down = curve(&c, Direction::Down);
            (up.join().unwrap(), down)
        });
        for &omega in &peaks {
            let mut c = sfd([false; 3]);
            c.drive.initial_lp_speed = omega;
            let mut steps = StepLoop::new(Simulation::new(&c), None);
            steps.advance(steps.sim().steps_for(2.0)).unwrap();
            let before = lp_amplitude(&mut steps, 0.2);
            steps.submit(Command::dampers(&set)).unwrap();
            steps.advance(steps.sim().steps_for(0.8)).unwrap();
            let after = lp_amplitude(&mut steps, 0.2);
            let (a_up, a_down) = (at(&up, omega), at(&down, omega));
            let sim = steps.sim();
            println!(
                "{set:?} at {omega}: {:.1} -> {:.1} µm (on-curve up {:.1}, down {:.1}); substepped {} contacts {:?}",
                before * 1e6, after * 1e6, a_up * 1e6, a_down * 1e6, sim.substepped_steps(), sim.wall_contacts_by_damper()
            );
            let near = |x: f64| (after - x).abs() <= 0.2 * x;
            let inside = after >= a_up.min(a_down) && after <= a_up.max(a_down);
            assert!(near(a_up) || near(a_down) || inside, "{set:?} at {omega}");
        }
    }
}

#[test]
fn the_switch_transient_converges_with_the_step() {
    // All three dampers switched on at 385 rad/s with the journals beyond
    // their clearance: the transient (film at the wall, sub-steps) at the
    // default step against a step 8 times smaller, the LP orbit over the
    // window 0.2–0.4 s and 0.8–1.0 s after the switch.
    let run = |divide: f64| {
        let mut c = sfd([false; 3]);
        c.drive.initial_lp_speed = 385.0;
        c.solver.time_step /= divide;
        let mut steps = StepLoop::new(Simulation::new(&c), None);
        steps.advance(steps.sim().steps_for(1.0)).unwrap();
        steps.submit(Command::dampers(&[true; 3])).unwrap();
        steps.advance(steps.sim().steps_for(0.2)).unwrap();
        let early = lp_amplitude(&mut steps, 0.2);
        steps.advance(steps.sim().steps_for(0.4)).unwrap();
        let late = lp_amplitude(&mut steps, 0.2);
        (early, late, steps.sim().substepped_steps())
    };
    let (coarse, fine) = (run(1.0), run(8.0));
    let error = |a: f64, b: f64| (a - b).abs() / b;
    println!(
        "transient at dt and dt/8: early {:.4e} vs {:.4e} ({:.1e}), late {:.4e} vs {:.4e} ({:.1e}); {} sub-stepped steps at dt",
        coarse.0, fine.0, error(coarse.0, fine.0), coarse.1, fine.1, error(coarse.1, fine.1), coarse.2
    );
    assert!(error(coarse.0, fine.0) < 1e-3 && error(coarse.1, fine.1) < 1e-4);
}
