//! What several of this crate's tests share: the housing accelerometers'
//! channel names and a shipped scenario's rig, plant, runner and sensors.

#![allow(dead_code)]

use rotor_measurement::sensors::SensorBank;
use rotor_model::sim::Simulation;
use rotor_scenario::{Scenario, ScenarioRunner};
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
        let scenario = Scenario::load(name).unwrap();
        let setup = scenario.rig_with("defect", &[], RigSetup::load).unwrap();
        let sim = Simulation::new(&setup.rig);
        let runner = ScenarioRunner::new(&scenario, &sim).unwrap();
        let bank = SensorBank::new(
            setup.rig.solver.time_step,
            &setup.acquisition,
            &setup.sensors,
            &setup.rig,
        )
        .unwrap();
        Self {
            setup,
            sim,
            runner,
            bank,
        }
    }
}
