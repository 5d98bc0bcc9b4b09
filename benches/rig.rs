//! Benchmarks: one right-hand-side evaluation per preset, RK4 throughput at
//! the default step (simulated seconds per wall second), and the 400-point
//! up-and-down sweep of preset `defect`.
//!
//! `cargo bench` runs them; `benches/compare.sh` adds the NumPy baseline and
//! prints the ratios.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use rotor_rig::config::RigConfig;
use rotor_rig::model::linear::static_equilibrium;
use rotor_rig::model::Rig;
use rotor_rig::sim::Simulation;
use rotor_rig::sweep::{self, Direction, SweepPlan};
use std::time::Duration;

/// A steady operating state of a preset: 0.5 s after start at its initial speed.
fn operating_point(preset: &str) -> Simulation {
    let config = RigConfig::preset(preset, &[]).expect("preset");
    let mut sim = Simulation::new(&config);
    sim.advance(0.5).expect("settles");
    sim
}

fn rhs(c: &mut Criterion) {
    let mut group = c.benchmark_group("rhs");
    for preset in ["defect", "sfd"] {
        let sim = operating_point(preset);
        let drive = sim.drive.at(sim.time());
        let state = *sim.state();
        let mut ds = [0.0; 16];
        group.bench_function(preset, |b| {
            b.iter(|| {
                sim.rig
                    .derivatives(black_box(&state), black_box(&drive), &mut ds)
            })
        });
    }
    // The SFD preset with its three dampers on: the film forces' cost.
    let mut config = RigConfig::preset("sfd", &[]).expect("preset");
    config
        .enable_dampers(&["lp-front".into(), "lp-rear".into(), "hp-front".into()])
        .expect("names");
    let rig = Rig::new(&config);
    let mut state = [0.0; 16];
    state[..8].copy_from_slice(&static_equilibrium(&rig, 0.0, 0.0).expect("equilibrium"));
    state[8..].copy_from_slice(&[1e-3, -2e-3, 1e-3, 2e-3, -1e-3, 3e-3, 1e-3, -2e-3]);
    let drive = rotor_rig::model::drive::Drive::constant(314.0, 1.3).at(0.1);
    let mut ds = [0.0; 16];
    group.bench_function("sfd_three_dampers", |b| {
        b.iter(|| rig.derivatives(black_box(&state), black_box(&drive), &mut ds))
    });
    group.finish();
}

fn realtime(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_0.1_simulated_s");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for preset in ["defect", "sfd"] {
        let mut sim = operating_point(preset);
        let steps = sim.steps_for(0.1);
        // Throughput in "elements" = simulated microseconds.
        group.throughput(Throughput::Elements(100_000));
        group.bench_function(preset, |b| {
            b.iter(|| sim.advance_steps(steps).expect("stable"))
        });
    }
    group.finish();
}

fn sweep_400(c: &mut Criterion) {
    let mut group = c.benchmark_group("sweep");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    let config = RigConfig::preset("defect", &[]).expect("preset");
    let plan = SweepPlan::new(550.0, 900.0, 350.0 / 399.0);
    group.bench_function("defect_400_points_up_and_down", |b| {
        b.iter(|| {
            std::thread::scope(|s| {
                let up = s.spawn(|| sweep::run(&config, &plan, Direction::Up, |_| {}));
                let down = s.spawn(|| sweep::run(&config, &plan, Direction::Down, |_| {}));
                (up.join().is_ok(), down.join().is_ok())
            })
        })
    });
    group.finish();
}

criterion_group!(benches, rhs, realtime, sweep_400);
criterion_main!(benches);
