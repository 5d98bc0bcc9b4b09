//! Runs `Simulation::step` in a loop and prints the speed, for timing runs
//! and instruction counts (callgrind) before and after a change:
//!
//! `cargo run --release -p rotor-model --example step_loop -- PRESET [STEPS] [--dampers] [--speed W] [--warmup N] [--heap] [--thread] [--baseline] [--fluctuation RMS] [--state]`
//!
//! `--dampers` switches all three squeeze film dampers on; `--warmup N`
//! (default 0) steps first, untimed, so the timed part sees the running
//! orbit. `--heap` keeps the simulation (the rig's constants, the state) on
//! the heap, where a long-lived program keeps it, while the stage data stays
//! on the stack: benches/stack_offset.py then moves one against the other.
//! `--thread` runs the loop on a spawned thread (its stack page aligned).
//! `--baseline` runs the loop compiled for baseline x86-64 even where the
//! processor has AVX2 (`Simulation::set_wide`); the line says which ran
//! (`wide=`) and ends with the state's bits folded into one hash, equal
//! for equal states. `--fluctuation RMS` gives both rotor speeds the random
//! fluctuation of relative RMS `RMS` (`drive.speed_fluctuation`; the
//! realism levels `lab` and `engine` set 0.001 and 0.002). `--state`
//! prints the final state on a second line, every component's digits, to
//! compare two builds' numerics.
//! Instructions per step under callgrind: run twice with different STEPS and
//! divide the difference of the totals by the difference of STEPS.
use rotor_model::config::RigConfig;
use rotor_model::sim::Simulation;
use rotor_model::wide::Wide;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut preset = "sfd".to_string();
    let mut steps: u64 = 200_000;
    let mut warmup: u64 = 0;
    let mut dampers = false;
    let mut on_heap = false;
    let mut in_thread = false;
    let mut baseline = false;
    let mut print_state = false;
    let mut speed: Option<f64> = None;
    let mut fluctuation: Option<f64> = None;
    let mut positional = 0;
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--dampers" => dampers = true,
            "--heap" => on_heap = true,
            "--thread" => in_thread = true,
            "--baseline" => baseline = true,
            "--state" => print_state = true,
            "--fluctuation" => {
                fluctuation = Some(
                    args.next()
                        .and_then(|r| r.parse().ok())
                        .expect("--fluctuation RMS"),
                )
            }
            "--speed" => speed = Some(args.next().and_then(|w| w.parse().ok()).expect("--speed W")),
            "--warmup" => {
                warmup = args
                    .next()
                    .and_then(|n| n.parse().ok())
                    .expect("--warmup N")
            }
            _ => {
                match positional {
                    0 => preset = arg,
                    1 => steps = arg.parse().expect("STEPS is a whole number"),
                    _ => panic!("unexpected argument {arg}"),
                }
                positional += 1;
            }
        }
    }
    let mut config = RigConfig::preset(&preset, &[]).expect("preset");
    if dampers {
        let all = ["lp-front", "lp-rear", "hp-front"].map(String::from);
        config.enable_dampers(&all).expect("damper names");
    }
    if let Some(w) = speed {
        config.drive.initial_lp_speed = w;
    }
    if let Some(rms) = fluctuation {
        config.drive.speed_fluctuation = rms;
    }
    let lp_speed = config.drive.initial_lp_speed;
    let wide = if baseline {
        Wide::baseline()
    } else {
        Wide::detect()
    };
    let run = move || {
        if on_heap {
            let mut sim = Box::new(Simulation::new(&config));
            sim.set_wide(wide);
            let wall = timed(&mut sim, warmup, steps);
            (wall, *sim)
        } else {
            let mut sim = Simulation::new(&config);
            sim.set_wide(wide);
            let wall = timed(&mut sim, warmup, steps);
            (wall, sim)
        }
    };
    let (wall, sim) = if in_thread {
        // A spawned thread's stack is a fresh mapping whose top is page aligned.
        std::thread::spawn(run)
            .join()
            .expect("the step loop thread")
    } else {
        run()
    };
    let simulated = steps as f64 * sim.dt();
    println!(
        "preset={preset} dampers={dampers} heap={on_heap} thread={in_thread} speed={} steps={steps} wall={wall:.4}s steps/s={:.0} \
         ns/step={:.1} real_time_factor={:.2} substepped={} x1={:e} state_hash={:016x} wide={}",
        lp_speed,
        steps as f64 / wall,
        1e9 * wall / steps as f64,
        simulated / wall,
        sim.substepped_steps(),
        sim.state()[0],
        state_hash(sim.state()),
        wide.is_wide(),
    );
    if print_state {
        println!("state={:?}", sim.state());
    }
}

/// The state's bits folded into 64 (FNV-1a over the components' bits).
fn state_hash(state: &[f64]) -> u64 {
    state.iter().fold(0xcbf2_9ce4_8422_2325, |h, x| {
        (h ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Steps `warmup` untimed, then `steps`: the wall seconds of the latter.
fn timed(sim: &mut Simulation, warmup: u64, steps: u64) -> f64 {
    sim.advance_steps(warmup).expect("stable");
    let start = Instant::now();
    sim.advance_steps(steps).expect("stable");
    start.elapsed().as_secs_f64()
}
