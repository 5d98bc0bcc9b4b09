//! Benchmarks: one right-hand-side evaluation per preset, RK4 throughput at
//! the default step, the library with its realistic sensors (the session's
//! step loop, messages dropped), and the 400-point up-and-down sweep of
//! preset `defect` on two threads.
//!
//! `cargo bench --bench rig` runs them. `python3 benches/compare.py` times
//! the programs users run instead (step_loop, the node, `rotor-rig record`
//! and `sweep`), each as several processes paired with the numba reference.

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use rotor_measurement::SensorSet;
use rotor_model::config::RigConfig;
use rotor_model::drive::Drive;
use rotor_model::linear::static_equilibrium;
use rotor_model::sim::Simulation;
use rotor_model::Rig;
use rotor_session::interface::{Clock, RigState, SampleBlock, Topic};
use rotor_session::sweep::{self, Direction, SweepPlan};
use rotor_session::{Outputs, RigSession, RigSetup};
use std::time::Duration;

/// Simulated time per iteration of the throughput benches, s.
const CHUNK_S: f64 = 0.1;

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
        let on = sim.dampers_on();
        let mut ds = [0.0; 16];
        group.bench_function(preset, |b| {
            b.iter(|| {
                sim.rig().derivatives(
                    black_box(&state),
                    &sim.rig().phases(black_box(&drive)),
                    on,
                    &mut ds,
                )
            })
        });
    }
    // The SFD preset with its three dampers on: the film forces' cost.
    let mut config = RigConfig::preset("sfd", &[]).expect("preset");
    config
        .enable_dampers(&["lp-front".into(), "lp-rear".into(), "hp-front".into()])
        .expect("names");
    let rig = Rig::new(&config);
    let on = rig.initial_dampers_on();
    let mut state = [0.0; 16];
    state[..8].copy_from_slice(&static_equilibrium(&rig, 0.0, 0.0).expect("equilibrium"));
    state[8..].copy_from_slice(&[1e-3, -2e-3, 1e-3, 2e-3, -1e-3, 3e-3, 1e-3, -2e-3]);
    let drive = Drive::constant(314.0, 1.3).at(0.1);
    let mut ds = [0.0; 16];
    group.bench_function("sfd_three_dampers", |b| {
        b.iter(|| {
            rig.derivatives(
                black_box(&state),
                &rig.phases(black_box(&drive)),
                on,
                &mut ds,
            )
        })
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
        let steps = sim.steps_for(CHUNK_S);
        // Throughput in "elements" = simulated microseconds.
        group.throughput(Throughput::Elements((CHUNK_S * 1e6) as u64));
        group.bench_function(preset, |b| {
            b.iter(|| sim.advance_steps(steps).expect("stable"))
        });
    }
    group.finish();
}

/// An [`Outputs`] sink that drops every message (counting blocks, so the
/// work cannot be optimised away).
#[derive(Default)]
struct Discard {
    blocks: u64,
}

impl Outputs for Discard {
    fn block(&mut self, _topic: &'static Topic, _set: &'static SensorSet, msg: SampleBlock) {
        self.blocks += black_box(msg).data.len() as u64;
    }
    fn state(&mut self, msg: RigState) {
        black_box(msg);
    }
    fn clock(&mut self, msg: Clock) {
        black_box(msg);
    }
}

/// The library with the realistic sensors of the default set-up: the
/// session's step loop (model, sensor chains, blocks, state messages), as
/// the node and the recorder run it, without DDS or a bag.
fn session(c: &mut Criterion) {
    let mut group = c.benchmark_group("session_0.1_simulated_s");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for preset in ["defect", "sfd"] {
        let setup = RigSetup::preset(preset, &[]).expect("preset");
        let mut session = RigSession::new(&setup, None, 0).expect("session");
        let mut out = Discard::default();
        let steps = session.steps_for(0.5);
        session.advance(steps, &mut out).expect("settles");
        group.throughput(Throughput::Elements((CHUNK_S * 1e6) as u64));
        group.bench_function(preset, |b| {
            b.iter(|| {
                let steps = session.steps_for(CHUNK_S);
                session.advance(steps, &mut out).expect("stable")
            })
        });
        black_box(out.blocks);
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

criterion_group!(benches, rhs, realtime, session, sweep_400);
criterion_main!(benches);
