//! Cost of the sensor chain per integration step: `Acquisition::feed` of
//! recorded observations of preset `defect` (51.2 kHz steps, 25.6 kHz
//! samples, 16 channels and the 2 keyphasors), realistic and ideal sensors. The observations are
//! recorded once, before timing, so the model's speed does not enter.
//!
//! `taskset -c 0 cargo bench -p rotor-measurement --bench feed` (add
//! `-- --save-baseline NAME` / `-- --baseline NAME` to compare).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use rotor_measurement::acquisition::Acquisition;
use rotor_measurement::config::SensorKind;
use rotor_measurement::config::{AcquisitionConfig, SensorsConfig};
use rotor_model::config::RigConfig;
use rotor_model::sim::{Observation, Simulation};
use std::time::Duration;

/// Steps fed per timed iteration.
const STEPS: usize = 4096;

fn recorded() -> (Simulation, Vec<Observation>) {
    let config = RigConfig::preset("defect", &[]).expect("preset");
    let mut sim = Simulation::new(&config);
    sim.advance(0.05).expect("stable");
    let obs = (0..STEPS)
        .map(|_| {
            sim.step().expect("stable");
            *sim.last_step_start()
        })
        .collect();
    (sim, obs)
}

fn feed(c: &mut Criterion) {
    let (sim, obs) = recorded();
    let time_step = sim.dt();
    let mut group = c.benchmark_group("acquisition_feed");
    group
        .throughput(Throughput::Elements(STEPS as u64))
        .measurement_time(Duration::from_secs(6));
    for kind in [SensorKind::Realistic, SensorKind::Ideal] {
        let sensors = SensorsConfig {
            kind,
            ..SensorsConfig::default()
        };
        let mut acq = Acquisition::from_config(
            time_step,
            &AcquisitionConfig::default(),
            &sensors,
            &sim.rig().config,
        )
        .expect("acquisition");
        let name = match kind {
            SensorKind::Realistic => "realistic_per_4096_steps",
            SensorKind::Ideal => "ideal_per_4096_steps",
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut blocks = 0_usize;
                for o in &obs {
                    acq.feed(sim.rig(), black_box(o), &mut |blk| {
                        blocks += blk.data.len();
                        drop(black_box(blk));
                    })
                    .expect("finite");
                }
                blocks
            })
        });
    }
    group.finish();
}

criterion_group!(benches, feed);
criterion_main!(benches);
