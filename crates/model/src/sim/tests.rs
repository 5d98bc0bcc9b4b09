//! The plant's unit tests: the step-start observation, blow-up reports,
//! the stage clock against the closed form, and RK4 over the shared stages.

use super::stage_clock::RESYNC_STEPS;
use super::*;

#[test]
fn last_step_start_is_the_instant_before_the_step() {
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    sim.advance_steps(10).unwrap();
    sim.drive.command(sim.time(), 900.0, 500.0, None);
    let before = sim.observe();
    sim.step().unwrap();
    assert_eq!(sim.last_step_start(), &before);
    assert_eq!(sim.last_step_start().time, 10.0 * sim.dt());
}

#[test]
fn blow_up_names_the_first_bad_component() {
    let config = RigConfig::preset("sfd", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    assert_eq!(sim.check(), Ok(()));
    let cases = [
        (3, BLOW_UP_LIMIT_M, 3),
        (5, -0.2, 5),
        (2, f64::NAN, 2),
        (DOF + 1, f64::INFINITY, DOF + 1),
        (DOF + 7, f64::NAN, DOF + 7),
    ];
    for (index, value, reported) in cases {
        let mut state = [0.0; STATE_LEN];
        state[index] = value;
        state[DOF + 7] = if index < DOF {
            f64::NAN
        } else {
            state[DOF + 7]
        };
        sim.hot.state = state;
        match sim.check() {
            Err(SimError::BlowUp { index: i, .. }) => assert_eq!(i, reported),
            other => panic!("{other:?}"),
        }
    }
    // Large but finite velocities are fine.
    sim.hot.state = [0.0; STATE_LEN];
    sim.hot.state[DOF] = 1e300;
    assert_eq!(sim.check(), Ok(()));
}

/// The largest difference between two phases' numbers: absolute for
/// the phasors and the defect angle, relative for the disc forces
/// (gravity makes them about 1 kN).
fn phase_difference(a: &DrivePhases, b: &DrivePhases) -> f64 {
    let angles = |p: &DrivePhases| {
        [
            p.lp.cos,
            p.lp.sin,
            p.hp.cos,
            p.hp.sin,
            p.cage.cage.cos,
            p.cage.cage.sin,
            p.cage.past_inner,
        ]
    };
    let (fa, fb) = (a.disc_forces_for_tests(), b.disc_forces_for_tests());
    let scale = fb.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
    let forces = fa.iter().zip(&fb).map(|(x, y)| (x - y).abs() / scale);
    angles(a)
        .iter()
        .zip(&angles(b))
        .map(|(x, y)| (x - y).abs())
        .chain(forces)
        .fold(0.0, f64::max)
}

#[test]
fn rotated_phases_stay_on_the_closed_form() {
    // Holding speed, the clock rotates its phasors; over several resyncs
    // they stay within 1e-13 of the closed form.
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    let mut worst = 0.0_f64;
    for _ in 0..3 * RESYNC_STEPS {
        sim.step().unwrap();
        assert!(sim.clock.is_at(sim.steps(), &sim.drive));
        let exact = sim.rig.phases(&sim.drive.at(sim.time()));
        worst = worst.max(phase_difference(&sim.clock.now, &exact));
    }
    println!("rotated phases: worst difference from the closed form {worst:.2e}");
    assert!(worst < 1e-13, "{worst:e}");
    assert!(sim.clock.half_step.is_some());
}

#[test]
fn a_growing_defect_keeps_the_phases_exact() {
    // Growth changes depth and span at every step and keeps the
    // rotating phasors; removing and re-inserting the defect between
    // the same steps forces the closed form. The two runs agree to the
    // recurrence's own error.
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut kept = Simulation::new(&config);
    let mut resynced = kept.clone();
    let base = kept.rig().bearing.defect.unwrap();
    for k in 0..2000 {
        let grown = DefectProfile {
            depth: base.depth * (1.0 + 1e-4 * k as f64),
            ..base
        };
        kept.set_defect(Some(grown));
        resynced.set_defect(None);
        resynced.set_defect(Some(grown));
        kept.step().unwrap();
        resynced.step().unwrap();
    }
    let scale = resynced.state()[..DOF]
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    for (a, b) in kept.state()[..DOF].iter().zip(&resynced.state()[..DOF]) {
        assert!((a - b).abs() <= 1e-10 * scale, "{a} vs {b}");
    }
}

#[test]
fn ramps_use_the_closed_form_and_a_new_program_resynchronises() {
    let config = RigConfig::preset("sfd", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    sim.advance_steps(100).unwrap();
    sim.drive.command(sim.time(), 400.0, 2000.0, None); // about 43 ms of ramp
    for _ in 0..200 {
        let before = sim.observe();
        sim.step().unwrap();
        assert_eq!(sim.last_step_start(), &before);
        assert!(sim.clock.half_step.is_none(), "ramping: no rotation");
        let exact = sim.rig.phases(&sim.drive.at(sim.time()));
        assert_eq!(sim.clock.now, exact);
    }
    sim.advance(0.05).unwrap(); // the ramp is over: rotations again
    assert!(sim.drive.holds_from(sim.time()));
    assert!(sim.clock.half_step.is_some());
    let exact = sim.rig.phases(&sim.drive.at(sim.time()));
    assert!(phase_difference(&sim.clock.now, &exact) < 1e-13);
}

#[test]
fn a_ramp_assigned_to_the_public_field_resynchronises_the_clock() {
    // `drive.lp` replaced by another program's ramp, past every method of
    // `Drive`: the next step starts from the new program's closed form
    // (a stale clock would keep turning the LP rotor at 314 rad/s).
    let config = RigConfig::preset("sfd", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    sim.advance_steps(100).unwrap();
    assert!(sim.clock.half_step.is_some());
    sim.drive.lp = Drive::constant(500.0, sim.drive.ratio()).lp;
    let before = sim.observe();
    sim.step().unwrap();
    assert_eq!(sim.last_step_start(), &before);
    assert_eq!(before.drive, sim.drive.at(100.0 * sim.dt()));
    assert_eq!(before.drive.lp.speed, 500.0);
    let exact = sim.rig.phases(&sim.drive.at(sim.time()));
    assert!(phase_difference(&sim.clock.now, &exact) < 1e-13);
}

#[test]
fn a_new_defect_invalidates_the_clock() {
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    sim.advance_steps(50).unwrap();
    let mut defect = sim.rig().bearing.defect.unwrap();
    defect.initial_angle = 1.0;
    sim.set_defect(Some(defect));
    let drive = sim.drive.at(sim.time());
    let phases = sim.rig().phases(&drive);
    let (accel, forces) = sim
        .rig()
        .accelerations(sim.state(), &phases, sim.dampers_on());
    let now = sim.observe();
    assert_eq!((now.accel, now.forces), (accel, forces));
    sim.step().unwrap();
    assert_eq!(sim.last_step_start(), &now);
}

#[test]
fn shared_stages_are_textbook_rk4() {
    // The same steps as RK4 over Rig::derivatives with the closed form
    // at every stage time, but for rounding.
    for preset in ["defect", "sfd"] {
        let config = RigConfig::preset(preset, &[]).unwrap();
        let mut sim = Simulation::new(&config);
        sim.advance_steps(200).unwrap();
        let (rig, drive, on) = (sim.rig().clone(), sim.drive, sim.dampers_on());
        let (mut y, mut rk4, t0) = (*sim.state(), Rk4::<STATE_LEN>::default(), sim.time());
        for i in 0..1000 {
            let t = t0 + i as f64 * sim.dt();
            rk4.step(
                |t, s, ds| rig.derivatives(s, &rig.phases(&drive.at(t)), on, ds),
                t,
                sim.dt(),
                &mut y,
            );
        }
        sim.advance_steps(1000).unwrap();
        for (i, (a, b)) in sim.state().iter().zip(&y).enumerate() {
            let scale = if i < DOF { 1e-4 } else { 1e-1 };
            assert!(
                (a - b).abs() < 1e-11 * scale,
                "{preset} [{i}]: {a:e} vs {b:e}"
            );
        }
    }
}

#[test]
fn steps_are_counted_to_the_nearest_whole_step() {
    let dt = 1.0 / 51200.0;
    // Whole numbers of steps in decimal that division misses in binary,
    // both ways (checked: 7423.999999999999 and 1792.0000000000002).
    assert!(0.145 / dt < 7424.0 && 0.035 / dt > 1792.0);
    assert_eq!(steps_in(0.145, dt), 7424);
    assert_eq!(steps_in(0.035, dt), 1792);
    assert_eq!(steps_in(0.3, dt), 15360);
    // A fraction rounds to the nearest step, a half away from zero.
    assert_eq!(steps_in(10.4 * dt, dt), 10);
    assert_eq!(steps_in(10.6 * dt, dt), 11);
    assert_eq!(steps_in(2.5 * 0.25, 0.25), 3);
    // Nothing for what is not a positive finite duration or step.
    for (duration, dt) in [
        (0.0, dt),
        (-1.0, dt),
        (f64::NAN, dt),
        (f64::INFINITY, dt),
        (1.0, 0.0),
        (1.0, f64::NAN),
    ] {
        assert_eq!(steps_in(duration, dt), 0, "{duration} s at {dt} s");
    }
    assert_eq!(steps_in(1e300, dt), u64::MAX, "saturates");
}

#[test]
fn a_diagnostics_take_spans_every_state_period_since_the_last() {
    // Preset sfd with all dampers on, spinning up through its orbit: the
    // peaks change from period to period. A take is the largest of the
    // periods' peaks since the last take (the state messages' values),
    // then starts again.
    let mut config = RigConfig::preset("sfd", &[]).unwrap();
    let all = ["lp-front", "lp-rear", "hp-front"].map(String::from);
    config.enable_dampers(&all).unwrap();
    let mut sim = Simulation::new(&config);
    for _ in 0..2 {
        let mut largest = PerSupport::filled(3, 0.0_f64);
        for period in 0..5 {
            sim.advance_steps(200 + 100 * period).unwrap();
            let peaks = sim.journal_peaks();
            for i in 0..3 {
                largest[i] = largest[i].max(peaks[i]);
            }
            sim.restart_journal_peaks();
        }
        sim.advance_steps(50).unwrap();
        let open = sim.journal_peaks();
        let taken = sim.take_journal_peaks();
        for i in 0..3 {
            assert_eq!(taken[i], largest[i].max(open[i]), "journal {i}");
            assert!(taken[i] > 0.0);
        }
    }
}

#[test]
fn the_step_data_lie_within_one_aligned_block_under_a_page() {
    // Two addresses less than 4096 bytes apart never share their low 12
    // bits, so no stage vector's load can wait on a store to another one
    // (4K aliasing), wherever the simulation is placed: the block is one
    // span from a cache-line start, each vector at a fixed offset.
    use std::mem::{align_of, offset_of, size_of};
    assert_eq!(align_of::<StepData>(), 64);
    assert!(size_of::<StepData>() < 4096, "{}", size_of::<StepData>());
    assert_eq!(offset_of!(StepData, state), 0);
    assert_eq!(offset_of!(StepData, stages), size_of::<State>());
    let sim = Simulation::new(&RigConfig::preset("sfd", &[]).unwrap());
    let block = &sim.hot as *const StepData as usize;
    assert_eq!(block % 64, 0);
    assert_eq!(sim.hot.state.as_ptr() as usize, block);
    println!(
        "StepData {} bytes; Simulation {} bytes",
        size_of::<StepData>(),
        size_of::<Simulation>()
    );
}

#[test]
fn the_cheap_stability_test_never_skips_needed_substeps() {
    // Preset sfd with its dampers on, the journals placed over a grid of
    // radii (to past the wall) and speeds, at a stiff film's time step too:
    // wherever `surely_stable` answers, the bound must give one sub-step,
    // and it must answer for journals well inside at ordinary speeds.
    let mut config = RigConfig::preset("sfd", &[]).unwrap();
    let all = ["lp-front", "lp-rear", "hp-front"].map(String::from);
    config.enable_dampers(&all).unwrap();
    let preset_dt = config.solver.time_step;
    for dt in [preset_dt, 2e-4, 2e-3] {
        config.solver.time_step = dt;
        let mut sim = Simulation::new(&config);
        let cl = sim.rig.dampers()[0].clearance;
        let (mut surely, mut answered_inside) = (0, false);
        for k in 0..=60 {
            let e = cl * f64::from(k) / 50.0;
            for speed in [0.0, 1e-3, 0.05, 1.0, 30.0] {
                let mut state = *sim.state();
                for (i, sup) in sim.rig.supports().iter().enumerate() {
                    let b = sup.point.rotor.base();
                    let angle = 0.9 * i as f64;
                    // Untilted: each journal sits where its rotor's centre is
                    // (the two on the LP rotor share the last one's place).
                    for j in [b + 2, b + 3, DOF + b + 2, DOF + b + 3] {
                        state[j] = 0.0;
                    }
                    state[b] = e * angle.cos();
                    state[b + 1] = e * angle.sin();
                    state[DOF + b] = -speed * angle.sin();
                    state[DOF + b + 1] = speed * angle.cos();
                }
                sim.set_state(state);
                if sim.surely_stable() {
                    surely += 1;
                    assert_eq!(
                        sim.substeps_by_bound(),
                        1,
                        "dt {dt} e/cl {} v {speed}",
                        e / cl
                    );
                    answered_inside |= k <= 25;
                }
            }
        }
        if dt == preset_dt {
            assert!(
                answered_inside && surely > 0,
                "the cheap test never answers at dt {dt}"
            );
        }
    }
}

#[test]
fn the_dispatched_loop_is_bit_identical_to_the_baseline_one() {
    // The loop compiled for AVX2 (where the processor has it) against the
    // same steps compiled for baseline x86-64, one `step` at a time: the
    // same operations in the same order, so the same bits (the state, the
    // step-start instant, the clock). Holds, a ramp (closed-form stages)
    // and a new program mid-run, the dampers off and on.
    let all = ["lp-front", "lp-rear", "hp-front"].map(String::from);
    for (preset, dampers) in [("defect", false), ("sfd", false), ("sfd", true)] {
        let mut config = RigConfig::preset(preset, &[]).unwrap();
        if dampers {
            config.enable_dampers(&all).unwrap();
        }
        let mut wide = Simulation::new(&config);
        let mut one_by_one = wide.clone();
        one_by_one.set_wide(Wide::baseline());
        let mut baseline = one_by_one.clone();
        for (steps, command) in [(700, Some(900.0)), (400, None), (1300, Some(600.0))] {
            wide.advance_steps(steps).unwrap();
            baseline.advance_steps(steps).unwrap();
            for _ in 0..steps {
                one_by_one.step().unwrap();
            }
            for other in [&baseline, &one_by_one] {
                let bits = |s: &Simulation| s.state().map(f64::to_bits);
                assert_eq!(bits(&wide), bits(other), "{preset} dampers {dampers}");
                assert_eq!(wide.last_step_start(), other.last_step_start());
                assert_eq!(wide.observe(), other.observe());
            }
            if let Some(target) = command {
                for sim in [&mut wide, &mut baseline, &mut one_by_one] {
                    sim.drive.command(sim.time(), target, 2000.0, None);
                }
            }
        }
        println!(
            "{preset} dampers {dampers}: dispatched to AVX2: {}",
            wide.wide().is_wide()
        );
    }
}
