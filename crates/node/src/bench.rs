//! `--bench-library S`: the speed of the bare library and of the library
//! with the acquisition (blocks assembled, not published), in simulated
//! seconds per wall second, on the set-up the node would run.
//! tests/ros/bench.sh compares them with the node running free.

use std::hint::black_box;
use std::time::Instant;

use ros2_glue::console::print_or_exit;
use rotor_measurement::Acquisition;
use rotor_model::sim::Simulation;
use rotor_session::{RigSetup, StepLoop};

/// Time `seconds` of simulated time both ways and print two BENCH lines.
pub fn library(setup: &RigSetup, seconds: f64) -> Result<(), String> {
    let mut sim = Simulation::new(&setup.rig);
    let steps = sim.steps_for(seconds);
    let t0 = Instant::now();
    sim.advance_steps(steps).map_err(|e| e.to_string())?;
    let bare = t0.elapsed().as_secs_f64();
    print_or_exit(format_args!(
        "BENCH bare sim_s={seconds} wall_s={bare:.3} real_time_factor={:.2}\n",
        seconds / bare
    ))
    .map_err(|e| e.to_string())?;

    // The node's step loop, with the configured sensor chain
    // (`sensors.kind`), blocks assembled and dropped.
    let mut acq = Acquisition::from_config(
        setup.rig.solver.time_step,
        &setup.acquisition,
        &setup.sensors,
        &setup.rig,
    )
    .map_err(|e| e.to_string())?;
    let mut steps_loop = StepLoop::new(Simulation::new(&setup.rig), None);
    let mut blocks = 0_u64;
    let mut sink = |b| {
        blocks += 1;
        black_box(b);
    };
    let t0 = Instant::now();
    steps_loop
        .run(steps, |rig, instant| acq.feed(rig, instant, &mut sink))
        .map_err(|e| e.to_string())?;
    let with_acq = t0.elapsed().as_secs_f64();
    print_or_exit(format_args!(
        "BENCH acquisition sim_s={seconds} wall_s={with_acq:.3} real_time_factor={:.2} blocks={blocks}\n",
        seconds / with_acq
    ))
    .map_err(|e| e.to_string())?;
    Ok(())
}
