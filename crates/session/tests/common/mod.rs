//! What several of this crate's tests share: the housing accelerometers'
//! channel names and a shipped scenario's rig, plant, runner and sensors.

#![allow(dead_code)]

use rotor_measurement::sensors::SensorBank;
use rotor_model::sim::Simulation;
use rotor_scenario::{GroundTruth, Scenario, ScenarioRunner};
use rotor_session::RigSetup;

/// The six housing accelerometer channels, in the order
/// `SensorFrame::accel` flattens them (support, then axis).
pub const HOUSING_CHANNELS: [&str; 6] = [
    "lp_front x",
    "lp_front y",
    "lp_rear x",
    "lp_rear y",
    "hp_front x",
    "hp_front y",
];

/// A scenario ready to play: its rig set-up, the plant, the runner and
/// the offline sensors.
pub struct ScenarioRig {
    pub setup: RigSetup,
    pub sim: Simulation,
    pub runner: ScenarioRunner,
    pub bank: SensorBank,
}

impl ScenarioRig {
    /// The built-in scenario `name` on its rig (`defect` if it names none).
    pub fn load(name: &str) -> Self {
        Self::load_with(name, &[])
    }

    /// [`Self::load`] with `overrides` (dotted keys, as `--set` gives
    /// them) after the scenario's own `set:`.
    pub fn load_with(name: &str, overrides: &[(&str, &str)]) -> Self {
        let scenario = Scenario::load(name).unwrap();
        let extra: Vec<(String, String)> = overrides
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let setup = scenario.rig_with("defect", &extra, RigSetup::load).unwrap();
        let sim = Simulation::new(&setup.rig);
        let runner = ScenarioRunner::new(&scenario, &sim).unwrap();
        let bank = setup.sensor_bank().unwrap();
        Self {
            setup,
            sim,
            runner,
            bank,
        }
    }
}

/// The six housing accelerometer signals (in [`HOUSING_CHANNELS`] order)
/// of preset `defect` with `overrides` (dotted keys, as `--set` gives
/// them): 1 s settling, then 4 s recorded; their sample rate and the
/// truth at the end.
pub fn housing_signals(overrides: &[(&str, &str)]) -> ([Vec<f64>; 6], f64, GroundTruth) {
    let over: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let setup = RigSetup::preset("defect", &over).unwrap();
    let mut sim = Simulation::new(&setup.rig);
    let mut bank = setup.sensor_bank().unwrap();
    let fs = bank.sample_rate_hz();
    let settle = sim.steps_for(1.0);
    let samples = (4.0 * fs).round() as usize;
    let mut signals: [Vec<f64>; 6] = Default::default();
    let mut step = 0;
    while signals[0].len() < samples {
        sim.step().unwrap();
        step += 1;
        if let Some(frame) = bank.push(sim.last_step_start(), sim.rig()) {
            if step > settle {
                for (housing, axes) in frame.accel.iter().enumerate() {
                    for (axis, v) in axes.iter().enumerate() {
                        signals[2 * housing + axis].push(*v);
                    }
                }
            }
        }
    }
    (signals, fs, GroundTruth::of(&sim))
}
