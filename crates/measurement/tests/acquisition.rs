//! The acquisition: the sample grid, blocks contiguous with exact stamps
//! for ideal and realistic chains, restarts, refused samples,
//! reproducibility by seed (the amplitude meter is tested in rotor-session).

mod common;

use common::{mean_chain, preset_rig};
use rotor_measurement::acquisition::{Acquisition, AcquisitionError, Block, ChannelSet};
use rotor_measurement::channels::{read_accelerations, read_displacements, taps, Location};
use rotor_measurement::clock::{SampleClock, NANOS_PER_SEC};
use rotor_measurement::config::{AcquisitionConfig, SensorKind, SensorsConfig};
use rotor_measurement::grid::{GridError, SampleGrid};
use rotor_measurement::sensors::{SensorBank, SensorChain};
use rotor_measurement::SensorSet;
use rotor_model::config::RigConfig;
use rotor_model::sim::{Observation, Simulation};

/// Preset `defect` and its first `steps` step-start observations, as the
/// session's loop feeds them.
fn observations(steps: usize) -> (Simulation, Vec<Observation>) {
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    let obs = (0..steps)
        .map(|_| {
            sim.step().unwrap();
            *sim.last_step_start()
        })
        .collect();
    (sim, obs)
}

fn acquisition(sim: &Simulation, block_size: u32, sensors: &SensorsConfig) -> Acquisition {
    let a = AcquisitionConfig {
        block_size,
        ..AcquisitionConfig::default()
    };
    Acquisition::from_config(sim.dt(), &a, sensors, &sim.rig().config).unwrap()
}

fn feed_all(acq: &mut Acquisition, sim: &Simulation, obs: &[Observation]) -> Vec<Block> {
    let mut blocks = Vec::new();
    for o in obs {
        acq.feed(sim.rig(), o, &mut |b| blocks.push(b)).unwrap();
    }
    blocks
}

fn of<'a>(blocks: &'a [Block], q: &SensorSet) -> Vec<&'a Block> {
    blocks.iter().filter(|b| b.set == q).collect()
}

#[test]
fn the_grid_is_checked_once_with_a_typed_error() {
    let (sim, _) = observations(1);
    let a = AcquisitionConfig {
        sample_rate_hz: 30_000.0,
        ..AcquisitionConfig::default()
    };
    let e = Acquisition::from_config(sim.dt(), &a, &SensorsConfig::default(), &preset_rig())
        .unwrap_err();
    assert!(
        matches!(
            e,
            AcquisitionError::Grid(GridError::NotWholeMultiple {
                sample_rate_hz: 30_000.0,
                ..
            })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("30000 Hz"), "{e}");
    let c = a.check(sim.dt()).unwrap_err();
    assert_eq!(c.field, "sample_rate_hz");
    assert!(c.rule.contains("whole multiple"), "{}", c.rule);
    assert!(SensorBank::new(sim.dt(), &a, &SensorsConfig::default(), &preset_rig()).is_err());
    let grid = AcquisitionConfig::default().grid(sim.dt()).unwrap();
    assert_eq!(
        (
            grid.decimation(),
            grid.step_rate_hz(),
            grid.sample_rate_hz()
        ),
        (2, 51_200.0, 25_600.0)
    );
}

#[test]
fn blocks_are_contiguous_with_exact_stamps_for_every_kind_of_sensor() {
    let (sim, obs) = observations(20 * 64 * 2 + 37);
    for kind in [SensorKind::Ideal, SensorKind::Realistic] {
        let sensors = SensorsConfig {
            kind,
            ..SensorsConfig::default()
        };
        let mut acq = acquisition(&sim, 64, &sensors);
        let blocks = feed_all(&mut acq, &sim, &obs);
        let (disp, acc, keys) = (
            of(&blocks, SensorSet::DISPLACEMENT),
            of(&blocks, SensorSet::ACCELERATION),
            of(&blocks, SensorSet::KEYPHASOR),
        );
        // Samples 0..=steps/2 were taken; 20 full blocks of 64 of each set.
        assert_eq!(
            (disp.len(), acc.len(), keys.len()),
            (20, 20, 20),
            "{kind:?}"
        );
        for set in [&disp, &acc, &keys] {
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
        let steps = obs.len() as u64;
        assert_eq!(acq.step(), steps);
        let probes = acq.set(SensorSet::DISPLACEMENT).unwrap();
        assert_eq!(probes.next_sample(), steps / 2 + 1);
        assert_eq!(probes.pending(), ((steps / 2 + 1) % 64) as usize);
        assert_eq!(disp[0].channel_names().len(), 10);
        assert_eq!(disp[0].unit(), "m");
        assert_eq!(acc[0].channel_names().len(), 6);
        assert_eq!(acc[0].unit(), "m/s^2");
        assert_eq!(keys[0].channel_names(), ["lp_keyphasor", "hp_keyphasor"]);
        assert_eq!(keys[0].unit(), "1");
    }
}

#[test]
fn the_realistic_acquisition_is_reproducible_by_seed() {
    let (sim, obs) = observations(4 * 64 * 2 + 3);
    let run = |seed: u64| {
        let sensors = SensorsConfig {
            seed,
            ..SensorsConfig::default()
        };
        feed_all(&mut acquisition(&sim, 64, &sensors), &sim, &obs)
    };
    let a = run(1);
    assert_eq!(a.len(), 12);
    assert_eq!(a, run(1), "same seed, same samples");
    assert_ne!(a, run(2), "another seed, other noise");
    // The probes read gap + displacement: ≈ 1.25 mm.
    let gap = SensorsConfig::default().probes.gap;
    let disp = of(&a, SensorSet::DISPLACEMENT);
    assert!(disp[0].data.iter().all(|v| (v - gap).abs() < 0.5e-3));
}

#[test]
fn the_bank_reads_every_channel_of_the_table_once_per_sample() {
    // Push n is step boundary n (an observation after step n): frames at
    // pushes D, 2D, …, on the output grid.
    let config = RigConfig::preset("defect", &[]).unwrap();
    let mut sim = Simulation::new(&config);
    let ideal = SensorsConfig {
        kind: SensorKind::Ideal,
        ..SensorsConfig::default()
    };
    let a = AcquisitionConfig::default();
    let mut bank = SensorBank::new(sim.dt(), &a, &ideal, &config).unwrap();
    let mut real = SensorBank::new(sim.dt(), &a, &SensorsConfig::default(), &config).unwrap();
    let mut frames = 0;
    for n in 1..=64_u64 {
        sim.step().unwrap();
        let o = sim.observe();
        let frame = bank.push(&o, sim.rig());
        let real_frame = real.push(&o, sim.rig());
        assert_eq!(frame.is_some(), n % 2 == 0, "push {n}");
        assert_eq!(real_frame.is_some(), n % 2 == 0);
        let (Some(f), Some(r)) = (frame, real_frame) else {
            continue;
        };
        frames += 1;
        assert_eq!(f.time, o.time);
        for q in [SensorSet::DISPLACEMENT, SensorSet::ACCELERATION] {
            let channels = q.channels_of(&config);
            let mut wanted = [0.0; 16];
            if q == SensorSet::DISPLACEMENT {
                read_displacements(&taps(&channels), sim.rig(), &o.state, &mut wanted);
            } else {
                read_accelerations(&taps(&channels), sim.rig(), &o.accel, &mut wanted);
            }
            for c in &channels {
                let want = wanted[c.data_index];
                let a = c.axis.expect("a point channel").index();
                let (got, realistic) = match c.location {
                    Location::Support(s) if q == SensorSet::ACCELERATION => {
                        (f.accel[s][a], r.accel[s][a])
                    }
                    Location::Support(s) => (f.probe[s][a], r.probe[s][a] - ideal.probes.gap),
                    Location::Disc(d) => (
                        f.disc[d.index()][a],
                        r.disc[d.index()][a] - ideal.probes.gap,
                    ),
                    Location::Shaft(_) => unreachable!("no keyphasor in these sets"),
                };
                assert_eq!(got, want, "{}", c.name);
                if q == SensorSet::DISPLACEMENT {
                    // Gap + displacement, within the noise (σ ≈ 0.11 µm).
                    assert!((realistic - want).abs() < 1e-6, "{}", c.name);
                }
            }
        }
    }
    assert_eq!(frames, 32);
    assert_eq!(real.clipped().total(), 0);
    assert_eq!(bank.sample_rate_hz(), 25_600.0);
}

#[test]
fn a_reset_drops_the_unfinished_block_and_resumes_at_the_next_boundary() {
    let (sim, obs) = observations(80);
    let mut acq = acquisition(&sim, 10, &SensorsConfig::default());
    let blocks = feed_all(&mut acq, &sim, &obs[..45]);
    // Samples 0..=22 taken (steps 0..=44): blocks 0–9 and 10–19 published.
    assert_eq!(of(&blocks, SensorSet::DISPLACEMENT).len(), 2);
    let at = acq.restart();
    assert_eq!(at, 60, "next boundary: sample 30 = step 60");
    let after = feed_all(&mut acq, &sim, &obs[..20]);
    let firsts: Vec<u64> = of(&after, SensorSet::DISPLACEMENT)
        .iter()
        .map(|b| b.first_sample)
        .collect();
    assert_eq!(firsts, vec![30]);
    assert_eq!(acq.time_nanos(), 80 * NANOS_PER_SEC / 51_200);
    // On a boundary nothing is dropped and no block is skipped.
    let mut acq = acquisition(&sim, 10, &SensorsConfig::default());
    let blocks = feed_all(&mut acq, &sim, &obs[..60]);
    assert_eq!(of(&blocks, SensorSet::DISPLACEMENT).len(), 3);
    assert_eq!(acq.restart(), 60);
    let after = feed_all(&mut acq, &sim, &obs[..20]);
    assert_eq!(of(&after, SensorSet::DISPLACEMENT)[0].first_sample, 30);
}

#[test]
fn a_filtering_chain_is_fed_every_step_and_emits_every_decimation() {
    let grid = SampleGrid::new(1.0 / 4000.0, 1000.0).unwrap();
    let mut set = ChannelSet::new(mean_chain(SensorSet::ACCELERATION, 4.0), &grid, 3).unwrap();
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
    let grid = SampleGrid::new(1.0 / 5000.0, 1000.0).unwrap();
    let probes = || SensorSet::DISPLACEMENT.channels_of(&preset_rig());
    let set = ChannelSet::ideal(SensorSet::DISPLACEMENT, probes(), &grid, 8).unwrap();
    let needed: Vec<u64> = (0..16).filter(|s| set.needs(*s)).collect();
    assert_eq!(needed, vec![0, 5, 10, 15]);
    let zero = ChannelSet::ideal(SensorSet::DISPLACEMENT, probes(), &grid, 0).unwrap_err();
    assert_eq!(zero, AcquisitionError::BlockSize { block_size: 0 });
}

#[test]
fn a_non_finite_sample_is_refused_and_not_stored() {
    let grid = SampleGrid::new(1e-3, 1000.0).unwrap();
    let probes = SensorSet::DISPLACEMENT.channels_of(&preset_rig());
    let mut set = ChannelSet::ideal(SensorSet::DISPLACEMENT, probes, &grid, 4).unwrap();
    set.feed(0, &[0.0; 10]).unwrap();
    let mut bad = [0.0; 10];
    bad[3] = f64::NAN;
    let e = set.feed(1, &bad).unwrap_err();
    assert!(matches!(
        &e,
        AcquisitionError::NonFinite {
            set: "displacement",
            channel,
            sample: 1,
            ..
        } if channel == "hp_disc_y"
    ));
    assert!(e.to_string().contains("hp_disc_y"), "{e}");
    assert_eq!(set.pending(), 1);
    assert_eq!(set.next_sample(), 1);
}

#[test]
fn stamps_stay_exact_for_days() {
    let c = SampleClock::new(25_600.0).unwrap();
    let day = 25_600_u64 * 86_400;
    assert_eq!(c.nanos_of(day), 86_400 * NANOS_PER_SEC);
    assert_eq!(c.nanos_of(day + 512) - c.nanos_of(day), 20_000_000);
    assert_eq!(c.sec_nanosec_of(day + 1), (86_400, 39_063));
}

/// The acquisition runs its chains over runs of up to 64 steps; its
/// samples are, bit for bit, those of the same chains fed step by step
/// (`SensorChain::read` then `SensorChain::feed`, every stage's
/// `process`), for the realistic chains with the `engine` signal
/// environment and keyphasor jitter, over blocks of a size that runs do
/// not divide.
#[test]
fn runs_of_steps_give_the_samples_of_step_by_step() {
    let (sim, obs) = observations(6 * 100 + 37);
    let sensors = SensorsConfig {
        environment: rotor_measurement::config::Realism::Engine.environment(),
        keyphasor: rotor_measurement::config::KeyphasorConfig {
            timing_jitter_s: 3e-6,
        },
        ..SensorsConfig::default()
    };
    let mut acq = acquisition(&sim, 50, &sensors);
    let blocks = feed_all(&mut acq, &sim, &obs);
    let grid = AcquisitionConfig::default().grid(sim.dt()).unwrap();
    let config = &sim.rig().config;
    for set in SensorSet::ALL {
        let mut chain = SensorChain::from_config(set, config, &sensors, &grid);
        let n = chain.channels();
        let mut samples: Vec<Vec<f64>> = vec![Vec::new(); n];
        for (k, o) in obs.iter().enumerate() {
            let sampling = (k as u64).is_multiple_of(grid.decimation());
            if !(sampling || chain.uses_every_step()) {
                continue;
            }
            let mut v = [0.0; 16];
            chain.read(sim.rig(), o, &mut v);
            chain.feed(&mut v[..n], sampling);
            if sampling {
                for (c, s) in samples.iter_mut().enumerate() {
                    s.push(v[c]);
                }
            }
        }
        let of_set = of(&blocks, set);
        assert_eq!(of_set.len(), 6, "{set:?}");
        for b in of_set {
            for (c, s) in samples.iter().enumerate() {
                let first = b.first_sample as usize;
                let want = &s[first..first + b.samples_per_channel];
                let got = b.channel(c);
                assert!(
                    want.iter()
                        .zip(got)
                        .all(|(w, g)| w.to_bits() == g.to_bits()),
                    "{set:?} channel {c} block at {first}"
                );
            }
        }
    }
}
