//! `--bench-library S`: the speed of the bare library and of the library
//! with the acquisition (blocks assembled, not published), in simulated
//! seconds per wall second, on the configuration the node would run.
//! tests/ros/bench.sh compares them with the node running free.

use std::hint::black_box;
use std::time::Instant;

use rotor_rig::acquisition::Acquisition;
// The node samples through the configured sensor chain (`sensors.kind`).
use rotor_rig::config::RigConfig;
use rotor_rig::sim::Simulation;

/// Time `seconds` of simulated time both ways and print two BENCH lines.
pub fn library(config: &RigConfig, seconds: f64) -> Result<(), String> {
    let mut sim = Simulation::new(config);
    let steps = sim.steps_for(seconds);
    let t0 = Instant::now();
    sim.advance_steps(steps).map_err(|e| e.to_string())?;
    let bare = t0.elapsed().as_secs_f64();
    println!(
        "BENCH bare sim_s={seconds} wall_s={bare:.3} real_time_factor={:.2}",
        seconds / bare
    );

    let mut sim = Simulation::new(config);
    let mut acq = Acquisition::from_config(config).map_err(|e| e.to_string())?;
    let mut blocks = 0_u64;
    let t0 = Instant::now();
    acq.advance(&mut sim, steps, &mut |b| {
        blocks += 1;
        black_box(b);
    })
    .map_err(|e| e.to_string())?;
    let with_acq = t0.elapsed().as_secs_f64();
    println!(
        "BENCH acquisition sim_s={seconds} wall_s={with_acq:.3} real_time_factor={:.2} blocks={blocks}",
        seconds / with_acq
    );
    Ok(())
}
