//! Feed `N` recorded steps of preset `defect` through the realistic
//! acquisition (default `sensors:` section), for instruction counts:
//!
//! ```text
//! valgrind --tool=callgrind target/release/examples/feed_cost 0
//! valgrind --tool=callgrind target/release/examples/feed_cost 200000
//! ```
//!
//! The difference of the two totals over 200 000 is the chain's cost per
//! step in instructions (the recording of the observations is the same in
//! both runs: the first 4096 steps are recorded and replayed in a loop).
//! With a second argument `hash`, it prints an FNV-1a hash of every
//! block's set, first sample and sample bits instead (to check that a
//! change leaves the samples bit for bit). With `time`, it prints the wall time per step of
//! the best of 5 runs of `N` steps for a few variants of the chain.

use rotor_measurement::acquisition::Acquisition;
use rotor_measurement::config::{AcquisitionConfig, SensorsConfig};
use rotor_model::config::RigConfig;
use rotor_model::sim::{Observation, Simulation};
use std::time::Instant;

fn run(sim: &Simulation, recorded: &[Observation], sensors: &SensorsConfig, steps: usize) -> usize {
    let mut acq = Acquisition::from_config(
        sim.dt(),
        &AcquisitionConfig::default(),
        sensors,
        &sim.rig().config,
    )
    .expect("acquisition");
    let mut values = 0_usize;
    for obs in recorded.iter().cycle().take(steps) {
        acq.feed(sim.rig(), obs, &mut |b| values += b.data.len())
            .expect("finite");
    }
    values
}

/// FNV-1a over every block of the realistic chain: set, first sample,
/// sample bits.
fn hash(sim: &Simulation, recorded: &[Observation], steps: usize) -> u64 {
    let mut acq = Acquisition::from_config(
        sim.dt(),
        &AcquisitionConfig::default(),
        &SensorsConfig::default(),
        &sim.rig().config,
    )
    .expect("acquisition");
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    let mut mix = |w: u64| {
        for byte in w.to_le_bytes() {
            h = (h ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for obs in recorded.iter().cycle().take(steps) {
        acq.feed(sim.rig(), obs, &mut |b| {
            mix(b.set.index() as u64);
            mix(b.first_sample);
            b.data.iter().for_each(|v| mix(v.to_bits()));
        })
        .expect("finite");
    }
    h
}

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let config = RigConfig::preset("defect", &[]).expect("preset");
    let mut sim = Simulation::new(&config);
    let recorded: Vec<_> = (0..4096)
        .map(|_| {
            sim.step().expect("stable");
            *sim.last_step_start()
        })
        .collect();
    let mode = args.next();
    if mode.as_deref() == Some("hash") {
        println!("{steps} steps, hash {:016x}", hash(&sim, &recorded, steps));
        return;
    }
    if mode.as_deref() != Some("time") {
        let mut sensors = SensorsConfig::default();
        if mode.as_deref() == Some("ideal") {
            sensors.kind = rotor_measurement::config::SensorKind::Ideal;
        }
        let values = run(&sim, &recorded, &sensors, steps);
        println!("{steps} steps, {values} values published");
        return;
    }
    let full = SensorsConfig::default();
    let mut quiet = full.clone();
    quiet.accelerometers.noise.enabled = false;
    quiet.probes.noise.enabled = false;
    let mut no_aa = full.clone();
    no_aa.anti_alias.enabled = false;
    let mut ideal = full.clone();
    ideal.kind = rotor_measurement::config::SensorKind::Ideal;
    for (name, s) in [
        ("realistic", full),
        ("no noise", quiet),
        ("no anti-alias", no_aa),
        ("ideal", ideal),
    ] {
        let best = (0..5)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(run(&sim, &recorded, &s, steps));
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        println!("{name:>14}: {:6.1} ns/step", best / steps as f64 * 1e9);
    }
}
