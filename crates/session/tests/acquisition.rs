//! The acquisition on the whole rig: blocks through a rig file, channel
//! values against the model, the configured chains (the block, grid, reset
//! and amplitude logic on its own is tested in
//! `crates/measurement/tests/acquisition.rs`).

use rotor_measurement::acquisition::{Acquisition, AcquisitionError, Block};
use rotor_measurement::grid::GridError;
use rotor_measurement::sensors::noise::noise_sigma;
use rotor_measurement::{channels, SensorSet};
use rotor_model::sim::Simulation;
use rotor_model::{coord, DOF};
use rotor_session::RigSetup;

fn preset(name: &str, over: &[(&str, &str)]) -> RigSetup {
    let over: Vec<(String, String)> = over
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    RigSetup::preset(name, &over).expect("preset")
}

/// `steps` steps of `sim`, each step's first stage fed to `acq`, as the
/// session's loop does.
fn advance(
    acq: &mut Acquisition,
    sim: &mut Simulation,
    steps: u64,
    sink: &mut impl FnMut(Block),
) -> Result<(), String> {
    for _ in 0..steps {
        sim.step().map_err(|e| e.to_string())?;
        acq.feed(sim.rig(), sim.last_step_start(), sink)
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn ideal_acquisition(setup: &RigSetup) -> Acquisition {
    Acquisition::ideal(setup.rig.solver.time_step, &setup.acquisition, &setup.rig)
        .expect("acquisition")
}

fn run(setup: &RigSetup, steps: u64) -> (Vec<Block>, Acquisition, Simulation) {
    let mut sim = Simulation::new(&setup.rig);
    let mut acq = ideal_acquisition(setup);
    let mut blocks = Vec::new();
    // In uneven pieces, as the node's ticks would cut it.
    let mut left = steps;
    let mut piece = 1;
    while left > 0 {
        let k = piece.min(left);
        advance(&mut acq, &mut sim, k, &mut |b| blocks.push(b)).expect("stable");
        left -= k;
        piece = piece * 3 % 997 + 1;
    }
    (blocks, acq, sim)
}

/// The blocks of set `set`, in order.
fn of<'a>(blocks: &'a [Block], set: &SensorSet) -> Vec<&'a Block> {
    blocks.iter().filter(|b| b.set == set).collect()
}

/// Integration steps per sample of `setup`.
fn decimation(setup: &RigSetup) -> u64 {
    let grid = setup.acquisition.grid(setup.rig.solver.time_step);
    grid.unwrap().decimation()
}

#[test]
fn ticks_in_uneven_pieces_give_the_blocks_of_one_run() {
    // The block, stamp and channel logic is the acquisition's own
    // (crates/measurement/tests/acquisition.rs, crates/measurement/src/
    // channels.rs); here: a rig file's run cut in the uneven pieces of the
    // node's ticks gives exactly the blocks of one uncut run, each set's
    // channels those of the table for the rig's supports.
    let cfg = preset("defect", &[("acquisition.block_size", "64")]);
    let d = decimation(&cfg);
    assert_eq!(d, 2, "25.6 kHz from a 51.2 kHz step");
    let steps = 20 * 64 * d + 37;
    let (blocks, acq, _) = run(&cfg, steps);
    let mut sim = Simulation::new(&cfg.rig);
    let mut uncut = ideal_acquisition(&cfg);
    let mut whole = Vec::new();
    advance(&mut uncut, &mut sim, steps, &mut |b| whole.push(b)).unwrap();
    assert_eq!(blocks, whole);
    assert_eq!(acq.step(), steps);
    let supports: Vec<_> = cfg.rig.supports.positions().collect();
    let table = |channels: Vec<rotor_measurement::ChannelSpec>| -> Vec<String> {
        channels.into_iter().map(|c| c.name).collect()
    };
    let (disp, acc) = (
        of(&blocks, SensorSet::DISPLACEMENT),
        of(&blocks, SensorSet::ACCELERATION),
    );
    // Samples 0..=steps/d were taken; 20 full blocks of 64 of each set.
    assert_eq!((disp.len(), acc.len()), (20, 20));
    assert_eq!(disp[19].start_nanos(), 19 * 2_500_000, "2.5 ms per block");
    assert_eq!(
        disp[0].channel_names(),
        table(channels::displacement_channels(&supports))
    );
    assert_eq!(disp[0].unit(), "m");
    assert_eq!(
        acc[0].channel_names(),
        table(channels::acceleration_channels(&supports))
    );
    assert_eq!(acc[0].unit(), "m/s^2");
}

#[test]
fn displacement_samples_are_the_model_at_the_sample_instants() {
    let cfg = preset("sfd", &[("acquisition.block_size", "32")]);
    let d = decimation(&cfg);
    let (blocks, _, _) = run(&cfg, 32 * d * 3);
    let disp = of(&blocks, SensorSet::DISPLACEMENT);
    let mut sim = Simulation::new(&cfg.rig);
    for k in 0..96_u64 {
        if k > 0 {
            sim.advance_steps(d).unwrap();
        }
        let q = &sim.state()[..DOF];
        let b = disp[(k / 32) as usize];
        let j = (k % 32) as usize;
        let sample = |name: &str| b.channel_by_name(name).unwrap()[j];
        assert_eq!(sample("lp_disc_x"), q[coord::X1]);
        assert_eq!(sample("lp_disc_y"), q[coord::Y1]);
        assert_eq!(sample("hp_disc_x"), q[coord::X2]);
        assert_eq!(sample("hp_disc_y"), q[coord::Y2]);
        for (i, name) in ["lp_front", "lp_rear", "hp_front"].iter().enumerate() {
            let (x, y) = sim.rig().supports()[i].point.of(q);
            assert_eq!(sample(&format!("{name}_x")), x);
            assert_eq!(sample(&format!("{name}_y")), y);
        }
    }
}

#[test]
fn accelerations_are_the_equations_of_motion_and_the_velocities_agree() {
    let cfg = preset("defect", &[("acquisition.block_size", "16")]);
    let d = decimation(&cfg);
    let (blocks, _, _) = run(&cfg, 16 * d * 4);
    let acc = of(&blocks, SensorSet::ACCELERATION);
    // Every step's state, to check the samples against q̈ exactly and
    // against the central difference of the support velocities.
    let mut sim = Simulation::new(&cfg.rig);
    let dt = sim.dt();
    let mut obs = vec![sim.observe()];
    for _ in 0..16 * d * 4 + 1 {
        sim.step().unwrap();
        obs.push(sim.observe());
    }
    let mut pairs = Vec::new();
    for k in 0..64_usize {
        let n = k * d as usize;
        let b = acc[k / 16];
        let j = k % 16;
        for i in 0..3 {
            let p = sim.rig().supports()[i].point;
            let (ax, ay) = p.of(&obs[n].accel);
            assert_eq!(b.channel(2 * i)[j], ax);
            assert_eq!(b.channel(2 * i + 1)[j], ay);
            if n < 2 {
                continue;
            }
            // Fourth-order central difference of the support velocity.
            let v = |m: usize| p.of(&obs[m].state[DOF..]);
            let (v2, v1, w1, w2) = (v(n + 2), v(n + 1), v(n - 1), v(n - 2));
            let fd = |a: f64, b: f64, c: f64, e: f64| (-a + 8.0 * b - 8.0 * c + e) / (12.0 * dt);
            pairs.push((ax, fd(v2.0, v1.0, w1.0, w2.0)));
            pairs.push((ay, fd(v2.1, v1.1, w1.1, w2.1)));
        }
    }
    // Relative to the larger of the value and 5 % of the largest value. The
    // roller contacts switch on and off ([δ]₊^(10/9) is not smooth), so a
    // few differences near those instants are poor: the bulk must agree.
    let scale = pairs.iter().fold(0.0_f64, |m, (a, _)| m.max(a.abs()));
    let mut rel: Vec<f64> = pairs
        .iter()
        .map(|(a, fd)| (fd - a).abs() / a.abs().max(0.05 * scale))
        .collect();
    rel.sort_by(f64::total_cmp);
    let (median, p90) = (rel[rel.len() / 2], rel[rel.len() * 9 / 10]);
    assert!(
        median < 1e-3 && p90 < 1e-2,
        "central difference vs q̈: median {median:e}, 90th percentile {p90:e}"
    );
}

#[test]
fn the_sample_rate_must_divide_the_step_rate() {
    let mut c = preset("defect", &[]);
    c.acquisition.sample_rate_hz = 30_000.0;
    let e = Acquisition::ideal(c.rig.solver.time_step, &c.acquisition, &c.rig).unwrap_err();
    assert!(
        matches!(
            e,
            AcquisitionError::Grid(GridError::NotWholeMultiple {
                step_rate_hz: 51_200.0,
                sample_rate_hz: 30_000.0,
                ..
            })
        ),
        "{e:?}"
    );
    // A rig file with it is refused by name.
    let over = [(
        "acquisition.sample_rate_hz".to_string(),
        "30000".to_string(),
    )];
    let msg = RigSetup::preset("defect", &over).unwrap_err().to_string();
    assert!(
        msg.contains("acquisition.sample_rate_hz") && msg.contains("whole multiple"),
        "{msg}"
    );
}

#[test]
fn the_configured_sensor_chain_is_reproducible_and_ideal_matches_the_ideal_sensor() {
    let collect = |cfg: &RigSetup| -> Vec<Block> {
        let mut sim = Simulation::new(&cfg.rig);
        let mut acq = cfg.acquisition().unwrap();
        let mut blocks = Vec::new();
        advance(&mut acq, &mut sim, 4 * 64 * 2 + 3, &mut |b| blocks.push(b)).unwrap();
        blocks
    };
    // Ideal kind: exactly the ideal sensor's blocks.
    let ideal = preset(
        "defect",
        &[("acquisition.block_size", "64"), ("sensors.kind", "ideal")],
    );
    let (plain, _, _) = run(&ideal, 4 * 64 * 2 + 3);
    let mut a = collect(&ideal);
    let mut b = plain;
    a.sort_by_key(|x| (x.first_sample, x.set.index()));
    b.sort_by_key(|x| (x.first_sample, x.set.index()));
    assert_eq!(a, b);
    // Realistic: same seed, same samples; another seed, other noise; the
    // probes read gap + displacement.
    let real = preset(
        "defect",
        &[
            ("acquisition.block_size", "64"),
            ("sensors.kind", "realistic"),
        ],
    );
    let r1 = collect(&real);
    assert_eq!(r1, collect(&real));
    let mut other = real.clone();
    other.sensors.seed += 1;
    assert_ne!(r1, collect(&other));
    assert_eq!(r1.len(), 12, "4 blocks of each of the 3 sets");
    // The probes read gap + the ideal run's displacement, sample by sample.
    // The anti-alias filter is off here (it delays and attenuates the
    // signal, which a sample-wise check cannot bound simply), so the only
    // difference is the white noise, added per sample with σ = ρ·√(fs/2)
    // (noise_sigma): every sample within 6σ, and without noise exactly.
    let displacements = |blocks: &[Block]| -> Vec<Block> {
        let blocks = of(blocks, SensorSet::DISPLACEMENT);
        blocks.into_iter().cloned().collect()
    };
    let ideal_disp = displacements(&b);
    let probe = |noise: &str| {
        let cfg = preset(
            "defect",
            &[
                ("acquisition.block_size", "64"),
                ("sensors.kind", "realistic"),
                ("sensors.anti_alias.enabled", "false"),
                ("sensors.probes.noise.enabled", noise),
            ],
        );
        (cfg.clone(), displacements(&collect(&cfg)))
    };
    let (cfg, noisy) = probe("true");
    let gap = cfg.sensors.probes.gap;
    let sample_rate = ideal_acquisition(&cfg).grid().sample_rate_hz();
    let sigma = noise_sigma(cfg.sensors.probes.noise.density, sample_rate);
    assert!(sigma > 0.0);
    assert_eq!(noisy.len(), ideal_disp.len());
    let mut sq = 0.0;
    let mut n = 0.0;
    for (r, i) in noisy.iter().zip(&ideal_disp) {
        assert_eq!(r.first_sample, i.first_sample);
        for (k, (&v, &x)) in r.data.iter().zip(&i.data).enumerate() {
            let e = v - (gap + x);
            assert!(
                e.abs() <= 6.0 * sigma,
                "sample {k}: {v} vs {gap} + {x} (σ {sigma})"
            );
            sq += e * e;
            n += 1.0;
        }
    }
    let rms = (sq / n).sqrt();
    assert!(
        rms > 0.8 * sigma && rms < 1.2 * sigma,
        "noise rms {rms} vs σ {sigma}"
    );
    let (cfg, quiet) = probe("false");
    for (r, i) in quiet.iter().zip(&ideal_disp) {
        let want: Vec<f64> = i.data.iter().map(|x| cfg.sensors.probes.gap + x).collect();
        assert_eq!(r.data, want);
    }
}

#[test]
fn steps_for_never_panics_and_saturates() {
    let cfg = preset("defect", &[]);
    let mut s = rotor_session::session::RigSession::new(&cfg, None, 0).unwrap();
    assert_eq!(s.steps_for(f64::NAN), 0);
    assert_eq!(s.steps_for(-1.0), 0);
    assert_eq!(s.steps_for(f64::INFINITY), 0, "not finite: nothing");
    assert_eq!(s.steps_for(1e300), u64::MAX, "huge: saturates");
    // The carry is not poisoned: a normal tick is exact again.
    let rate = s.acquisition().step_clock().rate_hz();
    assert_eq!(s.steps_for(100.0 / rate), 100);
    // Ticks of one and a half steps give 1 or 2 each (the nearest step,
    // the remainder carried), and ten of them the fifteen they ask for.
    let ticks: Vec<u64> = (0..10).map(|_| s.steps_for(1.5 / rate)).collect();
    assert!(ticks.iter().all(|&n| n == 1 || n == 2), "{ticks:?}");
    assert_eq!(ticks.iter().sum::<u64>(), 15, "{ticks:?}");
    // A tick that is a whole number of steps in decimal but not in binary
    // (0.145 s at 1/51200 s) counts exactly, tick after tick.
    assert_eq!(rate, 51200.0);
    for _ in 0..5 {
        assert_eq!(s.steps_for(0.145), 7424);
    }
}
