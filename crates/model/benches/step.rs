//! The step loop's cost: one right-hand side (with and without its
//! trigonometry), the contact power, and one RK4 step per preset, on the
//! orbit after 0.5 s (`cargo bench -p rotor-model --bench step`;
//! `taskset -c 0` pins it to one core). The RK4 benches also print the
//! speed as simulated seconds per wall second.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use rotor_model::config::RigConfig;
use rotor_model::fastmath::{pow_10_9, LINE_CONTACT_EXPONENT};
use rotor_model::sim::Simulation;
use rotor_model::STATE_LEN;
use std::time::{Duration, Instant};

const PRESETS: [&str; 2] = ["defect", "sfd"];

fn settled(preset: &str) -> Simulation {
    let config = RigConfig::preset(preset, &[]).expect("preset");
    let mut sim = Simulation::new(&config);
    sim.advance(0.5).expect("stable");
    sim
}

fn right_hand_side(c: &mut Criterion) {
    for preset in PRESETS {
        let sim = settled(preset);
        let drive = sim.drive.at(sim.time());
        let (state, on) = (*sim.state(), sim.dampers_on());
        let mut ds = [0.0; STATE_LEN];
        c.bench_function(&format!("rhs/{preset}"), |b| {
            b.iter(|| {
                sim.rig().derivatives(
                    black_box(&state),
                    &sim.rig().phases(black_box(&drive)),
                    on,
                    &mut ds,
                );
                black_box(&ds);
            })
        });
    }
}

fn right_hand_side_at_known_phases(c: &mut Criterion) {
    // What the stepper pays per stage: the trigonometry is shared per stage
    // time and not part of this.
    for preset in PRESETS {
        let sim = settled(preset);
        let phases = sim.rig().phases(&sim.drive.at(sim.time()));
        let (state, on) = (*sim.state(), sim.dampers_on());
        let mut ds = [0.0; STATE_LEN];
        c.bench_function(&format!("rhs_at/{preset}"), |b| {
            b.iter(|| {
                sim.rig()
                    .derivatives(black_box(&state), black_box(&phases), on, &mut ds);
                black_box(&ds);
            })
        });
    }
}

fn contact_power(c: &mut Criterion) {
    // 1024 deformations over the contact range, 1e-9…1e-4 m.
    let deltas: Vec<f64> = (0..1024)
        .map(|i| 1e-9 * 1e5_f64.powf(i as f64 / 1023.0))
        .collect();
    c.bench_function("contact_power/pow_10_9 ×1024", |b| {
        b.iter(|| black_box(&deltas).iter().map(|&d| pow_10_9(d)).sum::<f64>())
    });
    c.bench_function("contact_power/powf ×1024", |b| {
        b.iter(|| {
            black_box(&deltas)
                .iter()
                .map(|&d| d.powf(LINE_CONTACT_EXPONENT))
                .sum::<f64>()
        })
    });
}

fn rk4_step(c: &mut Criterion) {
    for preset in PRESETS {
        let mut sim = settled(preset);
        let dt = sim.dt();
        let (mut steps, mut wall) = (0u64, Duration::ZERO);
        c.bench_function(&format!("rk4_step/{preset}"), |b| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    sim.step().expect("stable");
                }
                let elapsed = start.elapsed();
                steps += iters;
                wall += elapsed;
                elapsed
            })
        });
        println!(
            "rk4_step/{preset}: {:.1}× real time (mean over all iterations)",
            steps as f64 * dt / wall.as_secs_f64()
        );
    }
}

criterion_group!(
    benches,
    right_hand_side,
    right_hand_side_at_known_phases,
    contact_power,
    rk4_step
);
criterion_main!(benches);
