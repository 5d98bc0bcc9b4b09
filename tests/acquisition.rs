//! The acquisition module: blocks, timestamps, channel values against the
//! model, resets, and the validation of commands.

use rotor_rig::acquisition::{
    decimation, Acquisition, AcquisitionError, AmplitudeMeter, Block, ChannelSet, CommandError,
    DefectChange, Quantity, SampleClock, SensorChain, SfdSwitch, SpeedCommand,
    ACCELERATION_CHANNELS, DISPLACEMENT_CHANNELS, NANOS_PER_SEC,
};
use rotor_rig::config::RigConfig;
use rotor_rig::model::{coord, DOF};
use rotor_rig::sim::Simulation;

fn preset(name: &str, over: &[(&str, &str)]) -> RigConfig {
    let over: Vec<(String, String)> = over
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    RigConfig::preset(name, &over).expect("preset")
}

fn run(config: &RigConfig, steps: u64) -> (Vec<Block>, Acquisition, Simulation) {
    let mut sim = Simulation::new(config);
    let mut acq = Acquisition::new(config).expect("acquisition");
    let mut blocks = Vec::new();
    // In uneven pieces, as the node's ticks would cut it.
    let mut left = steps;
    let mut piece = 1;
    while left > 0 {
        let k = piece.min(left);
        acq.advance(&mut sim, k, &mut |b| blocks.push(b))
            .expect("stable");
        left -= k;
        piece = piece * 3 % 997 + 1;
    }
    (blocks, acq, sim)
}

#[test]
fn blocks_are_contiguous_with_exact_stamps() {
    let cfg = preset("defect", &[("acquisition.block_size", "64")]);
    let d = decimation(&cfg).unwrap();
    assert_eq!(d, 2, "25.6 kHz from a 51.2 kHz step");
    let steps = 20 * 64 * d + 37;
    let (blocks, acq, _) = run(&cfg, steps);
    let disp: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.quantity == Quantity::Displacement)
        .collect();
    let acc: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.quantity == Quantity::Acceleration)
        .collect();
    // Samples 0..=steps/d were taken; 20 full blocks of 64 of each set.
    assert_eq!(disp.len(), 20);
    assert_eq!(acc.len(), 20);
    for set in [&disp, &acc] {
        for (i, b) in set.iter().enumerate() {
            assert_eq!(b.first_sample, 64 * i as u64);
            assert_eq!(b.samples_per_channel, 64);
            assert_eq!(b.data.len(), 64 * b.channel_names().len());
            // Exactly first_sample / 25600 s: 2.5 ms per block.
            assert_eq!(b.start_nanos(), 2_500_000 * i as u128);
            if i > 0 {
                assert_eq!(set[i - 1].end_sample(), b.first_sample, "gap or overlap");
            }
            assert!(b.data.iter().all(|v| v.is_finite()));
        }
    }
    assert_eq!(acq.step(), steps);
    assert_eq!(acq.displacement.next_sample(), steps / d + 1);
    assert_eq!(acq.displacement.pending(), ((steps / d + 1) % 64) as usize);
    assert_eq!(disp[0].channel_names(), &DISPLACEMENT_CHANNELS);
    assert_eq!(disp[0].unit(), "m");
    assert_eq!(acc[0].channel_names(), &ACCELERATION_CHANNELS);
    assert_eq!(acc[0].unit(), "m/s^2");
}

#[test]
fn displacement_samples_are_the_model_at_the_sample_instants() {
    let cfg = preset("sfd", &[("acquisition.block_size", "32")]);
    let d = decimation(&cfg).unwrap();
    let (blocks, _, _) = run(&cfg, 32 * d * 3);
    let disp: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.quantity == Quantity::Displacement)
        .collect();
    let mut sim = Simulation::new(&cfg);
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
            let (x, y) = sim.rig.supports[i].point.of(q);
            assert_eq!(sample(&format!("{name}_x")), x);
            assert_eq!(sample(&format!("{name}_y")), y);
        }
    }
}

#[test]
fn accelerations_are_the_equations_of_motion_and_the_velocities_agree() {
    let cfg = preset("defect", &[("acquisition.block_size", "16")]);
    let d = decimation(&cfg).unwrap();
    let (blocks, _, _) = run(&cfg, 16 * d * 4);
    let acc: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.quantity == Quantity::Acceleration)
        .collect();
    // Every step's state, to check the samples against q̈ exactly and
    // against the central difference of the support velocities.
    let mut sim = Simulation::new(&cfg);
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
            let p = sim.rig.supports[i].point;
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
fn a_filtering_chain_is_fed_every_step_and_emits_every_decimation() {
    /// Mean of the values since the last sample (a crude anti-alias filter).
    #[derive(Default)]
    struct Mean {
        sum: f64,
        n: u32,
    }
    impl SensorChain for Mean {
        fn feed(&mut self, physical: f64, sampling: bool) -> Option<f64> {
            self.sum += physical;
            self.n += 1;
            sampling.then(|| {
                let m = self.sum / f64::from(self.n);
                (self.sum, self.n) = (0.0, 0);
                m
            })
        }
    }
    let clock = SampleClock::new(1000.0).unwrap();
    let sensors = (0..6).map(|_| Mean::default()).collect();
    let mut set = ChannelSet::with_sensors(Quantity::Acceleration, sensors, 4, 3, clock).unwrap();
    let mut blocks = Vec::new();
    for step in 0..=24_u64 {
        assert!(set.needs(step));
        let v = [step as f64; 6];
        if let Some(b) = set.feed(step, &v).unwrap() {
            blocks.push(b);
        }
    }
    // Samples at steps 0, 4, …, 24: 7 samples, two full blocks of 3.
    assert_eq!(blocks.len(), 2);
    assert_eq!(blocks[0].channel(0), &[0.0, 2.5, 6.5]);
    assert_eq!(blocks[1].channel(5), &[10.5, 14.5, 18.5]);
    assert_eq!(blocks[1].first_sample, 3);
    assert_eq!(blocks[1].start_nanos(), 3 * NANOS_PER_SEC / 1000);
}

#[test]
fn ideal_sensors_skip_the_steps_between_samples() {
    let clock = SampleClock::new(1000.0).unwrap();
    let set = ChannelSet::ideal(Quantity::Displacement, 5, 8, clock).unwrap();
    let needed: Vec<u64> = (0..16).filter(|s| set.needs(*s)).collect();
    assert_eq!(needed, vec![0, 5, 10, 15]);
}

#[test]
fn a_non_finite_sample_is_refused_and_not_stored() {
    let clock = SampleClock::new(1000.0).unwrap();
    let mut set = ChannelSet::ideal(Quantity::Displacement, 1, 4, clock).unwrap();
    set.feed(0, &[0.0; 10]).unwrap();
    let mut bad = [0.0; 10];
    bad[3] = f64::NAN;
    let e = set.feed(1, &bad).unwrap_err();
    assert!(matches!(
        e,
        AcquisitionError::NonFinite {
            channel: "hp_disc_y",
            sample: 1,
            ..
        }
    ));
    assert!(e.to_string().contains("hp_disc_y"), "{e}");
    assert_eq!(set.pending(), 1);
    assert_eq!(set.next_sample(), 1);
}

#[test]
fn a_reset_drops_the_unfinished_block_and_resumes_at_the_next_boundary() {
    let cfg = preset("defect", &[("acquisition.block_size", "10")]);
    let mut sim = Simulation::new(&cfg);
    let mut acq = Acquisition::new(&cfg).unwrap();
    let mut blocks = Vec::new();
    acq.advance(&mut sim, 45, &mut |b| blocks.push(b)).unwrap();
    // Samples 0..=22 taken (steps 0..=44): blocks 0–9 and 10–19 published.
    assert_eq!(
        blocks
            .iter()
            .filter(|b| b.quantity == Quantity::Displacement)
            .count(),
        2
    );
    let at = acq.restart();
    assert_eq!(at, 60, "next boundary: sample 30 = step 60");
    let mut sim = Simulation::new(&cfg);
    let mut after = Vec::new();
    acq.advance(&mut sim, 20, &mut |b| after.push(b)).unwrap();
    let firsts: Vec<u64> = after
        .iter()
        .filter(|b| b.quantity == Quantity::Displacement)
        .map(|b| b.first_sample)
        .collect();
    assert_eq!(firsts, vec![30]);
    assert_eq!(acq.time_nanos(), 80 * NANOS_PER_SEC / 51_200);
}

#[test]
fn a_reset_on_a_block_boundary_drops_nothing_and_leaves_no_gap() {
    let cfg = preset("defect", &[("acquisition.block_size", "10")]);
    let mut sim = Simulation::new(&cfg);
    let mut acq = Acquisition::new(&cfg).unwrap();
    let mut blocks = Vec::new();
    // 60 steps = samples 0..=29: blocks 0–9, 10–19, 20–29 all complete.
    acq.advance(&mut sim, 60, &mut |b| blocks.push(b)).unwrap();
    let disp = |v: &[rotor_rig::acquisition::Block]| -> Vec<u64> {
        v.iter()
            .filter(|b| b.quantity == Quantity::Displacement)
            .map(|b| b.first_sample)
            .collect()
    };
    assert_eq!(disp(&blocks), vec![0, 10, 20]);
    let at = acq.restart();
    assert_eq!(
        at, 60,
        "on the boundary: the fresh simulation starts right there"
    );
    let mut sim = Simulation::new(&cfg);
    let mut after = Vec::new();
    acq.advance(&mut sim, 20, &mut |b| after.push(b)).unwrap();
    assert_eq!(disp(&after), vec![30], "no empty block skipped");
}

#[test]
fn stamps_stay_exact_for_days() {
    let c = SampleClock::new(25_600.0).unwrap();
    let day = 25_600_u64 * 86_400;
    assert_eq!(c.nanos_of(day), 86_400 * NANOS_PER_SEC);
    assert_eq!(c.nanos_of(day + 512) - c.nanos_of(day), 20_000_000);
    assert_eq!(c.sec_nanosec_of(day + 1), (86_400, 39_063));
}

#[test]
fn the_sample_rate_must_divide_the_step_rate() {
    let e = RigConfig::preset("defect", &[]).map(|mut c| {
        c.acquisition.sample_rate_hz = 30_000.0;
        Acquisition::new(&c).unwrap_err()
    });
    assert!(matches!(e, Ok(AcquisitionError::Rate { .. })), "{e:?}");
}

#[test]
fn amplitude_of_a_circular_orbit() {
    let clock = SampleClock::new(1000.0).unwrap();
    let mut set = ChannelSet::ideal(Quantity::Displacement, 1, 1000, clock).unwrap();
    let mut block = None;
    for k in 0..1000_u64 {
        let ph = std::f64::consts::TAU * 50.0 * k as f64 / 1000.0;
        let mut v = [0.0; 10];
        (v[0], v[1]) = (1e-3 + 2e-6 * ph.cos(), -5e-3 + 2e-6 * ph.sin());
        (v[2], v[3]) = (1e-6 * ph.cos(), 0.0);
        block = set.feed(k, &v).unwrap().or(block);
    }
    let mut m = AmplitudeMeter::default();
    m.add_block(&block.unwrap());
    let a = m.take().unwrap();
    assert!((a.lp - 2e-6).abs() < 1e-12, "{}", a.lp);
    assert!((a.hp - 1e-6 / 2f64.sqrt()).abs() < 1e-12, "{}", a.hp);
    assert!(m.take().is_none());
}

#[test]
fn speed_commands_are_checked_against_the_drive_limits() {
    let cfg = preset("defect", &[]);
    let ok = SpeedCommand::validate(800.0, 100.0, 0.0, &cfg).unwrap();
    assert_eq!(ok.speed_ratio, None);
    assert_eq!(
        SpeedCommand::validate(800.0, 100.0, 1.4, &cfg)
            .unwrap()
            .speed_ratio,
        Some(1.4)
    );
    let cases: [(f64, f64, f64, &str); 9] = [
        (f64::NAN, 100.0, 0.0, "target_lp_speed_rad_s = NaN"),
        (800.0, f64::INFINITY, 0.0, "ramp_rate_rad_s2 = inf"),
        (800.0, 100.0, f64::NAN, "speed_ratio = NaN"),
        (-1.0, 100.0, 0.0, "-1 rad/s is negative"),
        (
            1600.0,
            100.0,
            0.0,
            "1600 rad/s is above drive.max_lp_speed = 1500",
        ),
        (800.0, 0.0, 0.0, "ramp_rate_rad_s2 = 0"),
        (
            800.0,
            2500.0,
            0.0,
            "2500 rad/s^2 is above drive.max_ramp_rate = 2000",
        ),
        (800.0, 100.0, -1.3, "speed_ratio = -1.3"),
        (
            800.0,
            100.0,
            2.5,
            "speed_ratio = 2.5 is above drive.max_speed_ratio = 2",
        ),
    ];
    for (t, r, l, want) in cases {
        let e = SpeedCommand::validate(t, r, l, &cfg)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "({t}, {r}, {l}): {e}");
    }
}

#[test]
fn a_speed_command_ramps_with_continuous_angles() {
    let cfg = preset("defect", &[]);
    let mut sim = Simulation::new(&cfg);
    sim.advance_steps(100).unwrap();
    let before = sim.drive.at(sim.time());
    SpeedCommand::validate(800.0, 1000.0, 0.0, &cfg)
        .unwrap()
        .apply(&mut sim);
    let after = sim.drive.at(sim.time());
    assert_eq!(before.lp.angle, after.lp.angle);
    assert_eq!(before.lp.speed, after.lp.speed);
    sim.advance(0.2).unwrap();
    let d = sim.drive.at(sim.time());
    assert!((d.lp.speed - 800.0).abs() < 1e-9);
    assert!((d.hp.speed - 1.28 * 800.0).abs() < 1e-9);
}

#[test]
fn dampers_switch_between_steps_unless_the_journal_is_beyond_the_wall() {
    let cfg = preset("sfd", &[]);
    let mut sim = Simulation::new(&cfg);
    SfdSwitch::validate([true, false, true], &sim)
        .unwrap()
        .apply(&mut sim);
    assert_eq!(sim.rig.dampers_on(), [true, false, true]);
    sim.advance(0.05).unwrap();
    // Put the LP journals beyond their clearance: switching LP rear on is
    // refused (LP front is on already and is not judged again).
    let mut state = *sim.state();
    state[coord::Y1] = -0.5e-3;
    sim.set_state(state);
    let e = SfdSwitch::validate([true, true, true], &sim).unwrap_err();
    assert!(
        matches!(e, CommandError::JournalOutsideClearance { support: "lp-rear", ratio, .. } if ratio > 1.0),
        "{e:?}"
    );
    assert!(e.to_string().contains("eccentricity ratio"), "{e}");
    // Switching off is always accepted.
    SfdSwitch::validate([false; 3], &sim)
        .unwrap()
        .apply(&mut sim);
    assert_eq!(sim.rig.dampers_on(), [false; 3]);
    // A state that is not finite cannot be judged.
    state[coord::X1] = f64::NAN;
    sim.set_state(state);
    let e = SfdSwitch::validate([true; 3], &sim).unwrap_err();
    assert!(matches!(e, CommandError::NotFinite { .. }), "{e:?}");
}

#[test]
fn defect_changes_follow_the_configuration_rules() {
    let cfg = preset("sfd", &[]);
    let mut sim = Simulation::new(&cfg);
    assert!(sim.rig.bearing.defect.is_none());
    let c = DefectChange::validate(true, 10e-6, 5e-3, 0.5, &cfg).unwrap();
    c.apply(&mut sim);
    let d = sim.rig.bearing.defect.expect("inserted");
    assert_eq!(d.depth, 10e-6);
    assert!((d.span - 5e-3 / 0.058).abs() < 1e-15);
    assert!(sim.rig.config.defect.present);
    let e = DefectChange::validate(true, 10e-6, 1.0, 0.0, &cfg)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("defect.length") && e.contains("circumference"),
        "{e}"
    );
    let e = DefectChange::validate(true, -1e-6, 5e-3, 0.0, &cfg)
        .unwrap_err()
        .to_string();
    assert!(e.contains("defect.depth"), "{e}");
    DefectChange::validate(false, f64::NAN, f64::NAN, f64::NAN, &sim.rig.config)
        .unwrap()
        .apply(&mut sim);
    assert!(sim.rig.bearing.defect.is_none());
}

#[test]
fn amplitude_meters_merge_like_one() {
    let clock = SampleClock::new(1000.0).unwrap();
    let mut set = ChannelSet::ideal(Quantity::Displacement, 1, 100, clock).unwrap();
    let mut blocks = Vec::new();
    for k in 0..300_u64 {
        let ph = 0.37 * k as f64;
        let mut v = [0.0; 10];
        (v[0], v[1]) = (3e-5 + 1e-6 * ph.cos(), -2e-5 + 1e-6 * (1.3 * ph).sin());
        (v[2], v[3]) = (1e-4 + 5e-7 * ph.sin(), 4e-7 * k as f64 / 300.0);
        if let Some(b) = set.feed(k, &v).unwrap() {
            blocks.push(b);
        }
    }
    let mut whole = AmplitudeMeter::default();
    let mut merged = AmplitudeMeter::default();
    for b in &blocks {
        whole.add_block(b);
        let mut one = AmplitudeMeter::default();
        one.add_block(b);
        merged.merge(&one);
    }
    let (a, b) = (whole.take().unwrap(), merged.take().unwrap());
    assert_eq!(a.samples, 300);
    assert_eq!(b.samples, 300);
    assert!((a.lp - b.lp).abs() < 1e-12 * a.lp, "{} {}", a.lp, b.lp);
    assert!((a.hp - b.hp).abs() < 1e-12 * a.hp, "{} {}", a.hp, b.hp);
}

#[test]
fn the_configured_sensor_chain_is_reproducible_and_ideal_matches_the_ideal_sensor() {
    use rotor_rig::acquisition::Sensor;
    let collect = |cfg: &RigConfig| -> Vec<Block> {
        let mut sim = Simulation::new(cfg);
        let mut acq = Acquisition::<Sensor>::from_config(cfg).unwrap();
        let mut blocks = Vec::new();
        acq.advance(&mut sim, 4 * 64 * 2 + 3, &mut |b| blocks.push(b))
            .unwrap();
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
    a.sort_by_key(|x| (x.first_sample, x.quantity == Quantity::Acceleration));
    b.sort_by_key(|x| (x.first_sample, x.quantity == Quantity::Acceleration));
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
    assert_eq!(r1.len(), 8);
    // The probes read gap + the ideal run's displacement, sample by sample.
    // The anti-alias filter is off here (it delays and attenuates the
    // signal, which a sample-wise check cannot bound simply), so the only
    // difference is the white noise, added per step with σ = ρ·√(fs_step/2)
    // (noise_sigma): every sample within 6σ, and without noise exactly.
    let displacements = |blocks: &[Block]| -> Vec<Block> {
        blocks
            .iter()
            .filter(|b| b.quantity == Quantity::Displacement)
            .cloned()
            .collect()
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
    let step_rate = Acquisition::new(&cfg).unwrap().step_clock().rate_hz();
    let sigma = cfg.sensors.probes.noise.density * (0.5 * step_rate).sqrt();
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
    let mut s = rotor_rig::session::RigSession::new(&cfg, None, 0).unwrap();
    assert_eq!(s.steps_for(f64::NAN), 0);
    assert_eq!(s.steps_for(-1.0), 0);
    assert_eq!(s.steps_for(f64::INFINITY), 0, "not finite: nothing");
    assert_eq!(s.steps_for(1e300), u64::MAX, "huge: saturates");
    // The carry is not poisoned: a normal tick is exact again.
    let rate = s.acq.step_clock().rate_hz();
    assert_eq!(s.steps_for(100.0 / rate), 100);
}
