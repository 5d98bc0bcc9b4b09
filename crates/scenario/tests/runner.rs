//! Scenarios run on the plant: events act at step boundaries, speed
//! segments and defect growth follow their closed forms, and a runner
//! started mid-run counts from its start. (The file format's tests are in
//! file_format.rs; a fault onset seen through the sensors and the envelope
//! is crates/session/tests/scenario.rs.)

use rotor_model::config::RigConfig;
use rotor_model::sim::Simulation;
use rotor_scenario::{GroundTruth, Scenario, ScenarioRunner};

fn scenario(text: &str) -> Scenario {
    Scenario::from_yaml_str(text, "test.yaml").unwrap_or_else(|e| panic!("{e}"))
}

fn defect_rig() -> RigConfig {
    RigConfig::preset("defect", &[]).unwrap()
}

#[test]
fn events_apply_before_the_step_that_starts_at_their_time() {
    let s = scenario(
        "duration: 0.01\nevents:\n  - { at: 0.005, sfd: { hp_front: true } }\n  - { at: 0.005, defect: { present: false } }\n",
    );
    let mut sim = Simulation::new(&defect_rig());
    let mut runner = ScenarioRunner::new(&s, &sim).unwrap();
    let due = sim.steps_for(0.005);
    assert_eq!(due, 256);
    assert_eq!(runner.end_step(), 512);
    while !runner.finished(&sim) {
        let before = sim.steps();
        let applied = runner.apply_due(&mut sim, &mut |c, e| panic!("{c:?}: {e}"));
        assert_eq!(applied, if before == due { 2 } else { 0 }, "step {before}");
        assert_eq!(sim.dampers_on()[2], before >= due);
        assert_eq!(sim.rig().bearing.defect.is_some(), before < due);
        assert_eq!(sim.rig().defect().present, before < due);
        sim.step().unwrap();
    }
    assert_eq!(sim.steps(), 512);
}

#[test]
fn speed_segments_hold_ramp_and_dwell() {
    let s = scenario(
        "duration: 0.05\nspeed:\n  - { hold: 600.0, for: 0.01 }\n  - { ramp: 620.0, rate: 1000.0, ratio: 1.3 }\n  - { dwell: 0.01 }\n  - { ramp: 610.0, rate: 2000.0 }\n",
    );
    let mut sim = Simulation::new(&defect_rig());
    let mut runner = ScenarioRunner::new(&s, &sim).unwrap();
    let mut at = |t: f64, sim: &mut Simulation| {
        while sim.time() < t - 1e-12 {
            runner.step(sim).unwrap();
        }
        sim.drive.at(sim.time())
    };
    let k = at(0.005, &mut sim);
    assert_eq!(k.lp.speed, 600.0);
    assert!((k.hp.speed - 1.28 * 600.0).abs() < 1e-9);
    // Ramp 600 → 620 at 1000 rad/s² from 0.01 s: 20 ms, HP at 1.3×.
    let k = at(0.02, &mut sim);
    assert!((k.lp.speed - 610.0).abs() < 1e-9, "{}", k.lp.speed);
    assert!((k.lp.accel - 1000.0).abs() < 1e-9);
    assert!((k.hp.accel - 1300.0).abs() < 1e-9);
    let k = at(0.035, &mut sim);
    assert!((k.lp.speed - 620.0).abs() < 1e-9);
    assert_eq!(k.lp.accel, 0.0);
    // Dwell 0.03 … 0.04, then down to 610 at 2000 rad/s² (5 ms).
    let k = at(0.0425, &mut sim);
    assert!((k.lp.speed - 615.0).abs() < 1e-9, "{}", k.lp.speed);
    let k = at(0.05, &mut sim);
    assert!((k.lp.speed - 610.0).abs() < 1e-9);
    assert!((k.hp.speed - 1.3 * 610.0).abs() < 1e-9);
}

#[test]
fn defect_grows_linearly_and_stops_at_its_limit() {
    let s = scenario(
        "duration: 0.05\nevents:\n  - { at: 0.0, defect: { present: true, depth: 10.0e-6, length: 5.0e-3, initial_angle: 0.5 } }\n  - { at: 0.01, defect_growth: { depth_rate: 1.0e-3, until_depth: 30.0e-6, length_rate: 0.1, until_length: 6.0e-3 } }\n",
    );
    let mut sim = Simulation::new(&defect_rig());
    let mut runner = ScenarioRunner::new(&s, &sim).unwrap();
    let mut seen = Vec::new();
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
        seen.push(GroundTruth::of(&sim));
    }
    let dt = sim.dt();
    for g in &seen {
        // The truth of a step is the model that made it: the growth at the
        // step's start, (time − dt).
        let t = g.time - dt;
        let grow = (t - 0.01).max(0.0);
        let depth = (10e-6 + 1e-3 * grow).min(30e-6);
        let length = (5e-3 + 0.1 * grow).min(6e-3);
        assert!(g.defect_present);
        assert!(
            (g.defect_depth - depth).abs() < 1e-12,
            "t = {t}: {}",
            g.defect_depth
        );
        assert!(
            (g.defect_length - length).abs() < 1e-12,
            "t = {t}: {}",
            g.defect_length
        );
        assert!((g.defect_span - g.defect_length / 0.058).abs() < 1e-12);
        let theta = (g.lp_angle + 0.5).rem_euclid(std::f64::consts::TAU);
        assert!((g.defect_angle - theta).abs() < 1e-9);
    }
    assert_eq!(sim.rig().defect().depth, 30e-6);
    assert!((sim.rig().defect().length - 6e-3).abs() < 1e-15);
}

#[test]
fn a_runner_started_mid_run_counts_from_its_start() {
    // As the node does: the simulation has been running at 700 rad/s.
    let s = scenario("duration: 0.01\nspeed:\n  - { ramp: 710.0, rate: 2000.0 }\nevents:\n  - { at: 0.002, sfd: { lp_front: true } }\n");
    let mut sim = Simulation::new(&defect_rig());
    sim.advance_steps(1_000).unwrap();
    let mut runner = ScenarioRunner::new(&s, &sim).unwrap();
    assert_eq!(runner.start_step(), 1_000);
    assert_eq!(runner.end_step(), 1_000 + 512);
    let on_at = 1_000 + sim.steps_for(0.002);
    while !runner.finished(&sim) {
        let before = sim.steps();
        runner.step(&mut sim).unwrap();
        assert_eq!(sim.dampers_on()[0], before >= on_at);
    }
    // 700 → 710 rad/s at 2000 rad/s² takes 5 ms, from the runner's start.
    let k = sim.drive.at(sim.time());
    assert_eq!(k.lp.speed, 710.0);
    let t_mid = 1_000.0 * sim.dt() + 0.0025;
    assert!((sim.drive.at(t_mid).lp.speed - 705.0).abs() < 1e-9);
}

/// A growth is checked whole when it starts, on the defect the plant then
/// has: one moved from outside (a node's command) onto a roller, whose
/// surface is shorter than the growth's `until_length`, refuses the
/// growth at its start, naming its line, and keeps its size.
#[test]
fn a_growth_that_would_outgrow_the_defect_it_finds_is_refused_at_its_start() {
    use rotor_model::command::Command;
    use rotor_model::config::{DefectLocation, DefectParams};
    let rig = defect_rig();
    let b = rig.bearing;
    // A roller defect must be shorter than half the roller's circumference.
    let roller_limit = std::f64::consts::PI * 0.5 * (b.outer_radius - b.inner_radius);
    let until = 2.0 * roller_limit;
    assert!(until < std::f64::consts::TAU * b.inner_radius);
    let s = scenario(&format!(
        "duration: 0.02\nevents:\n  - {{ at: 0.0, defect: {{ present: true, depth: 10.0e-6, length: 5.0e-3, initial_angle: 0.5 }} }}\n  - {{ at: 0.01, defect_growth: {{ length_rate: 1.0, until_length: {until:e} }} }}\n"
    ));
    let mut sim = Simulation::new(&rig);
    let mut runner = ScenarioRunner::new(&s, &sim).unwrap();
    let roller = DefectParams {
        present: true,
        depth: 10e-6,
        length: 5e-3,
        initial_angle: 0.5,
        location: DefectLocation::Roller,
        waviness: 0,
    };
    let mut refused = Vec::new();
    while !runner.finished(&sim) {
        if sim.steps() == 10 {
            Command::Defect(roller).apply_to(&mut sim).unwrap();
        }
        runner.apply_due(&mut sim, &mut |c, e| refused.push((c.line, e.to_string())));
        assert_eq!(
            runner.next_due_step(&sim),
            if sim.steps() < 512 { 512 } else { u64::MAX },
            "nothing grows: the next command is the growth's, then none"
        );
        sim.step().unwrap();
    }
    assert_eq!(refused.len(), 1, "{refused:?}");
    assert_eq!(refused[0].0, 4, "{refused:?}");
    assert!(refused[0].1.contains("length"), "{refused:?}");
    assert_eq!(sim.rig().defect(), roller);
}
