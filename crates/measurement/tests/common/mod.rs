//! Custom sensor stages shared by the integration tests: a chain whose
//! output has a closed form (the mean of the values since the last sample).
#![allow(dead_code)] // each test file uses its own part

use rotor_measurement::sensors::{Rate, SensorChain, Stage};
use rotor_measurement::SensorSet;
use rotor_model::config::RigConfig;

/// The running sum of every channel's values (at the step rate).
#[derive(Debug, Clone)]
pub struct Sum(pub Vec<f64>);

impl Stage for Sum {
    fn kind(&self) -> &'static str {
        "sum"
    }
    fn rate(&self) -> Rate {
        Rate::Step
    }
    fn process(&mut self, values: &mut [f64]) {
        for (s, v) in self.0.iter_mut().zip(values) {
            *s += *v;
            *v = *s;
        }
    }
    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
    }
}

/// The increase of every channel's value since the last sample, over the
/// decimation (at the sample rate).
#[derive(Debug, Clone)]
pub struct MeanSinceLast {
    pub last: Vec<f64>,
    pub decimation: f64,
}

impl Stage for MeanSinceLast {
    fn kind(&self) -> &'static str {
        "mean_since_last"
    }
    fn rate(&self) -> Rate {
        Rate::Sample
    }
    fn process(&mut self, values: &mut [f64]) {
        for (l, v) in self.last.iter_mut().zip(values) {
            let sum = *v;
            *v = (sum - *l) / self.decimation;
            *l = sum;
        }
    }
    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
    }
}

/// Preset `defect`'s rig (three supports).
pub fn preset_rig() -> RigConfig {
    RigConfig::preset("defect", &[]).expect("preset")
}

/// The mean of every channel's values since the last sample: a running
/// sum at the step rate, differenced at the sample rate (`set` on preset
/// `defect`'s rig).
pub fn mean_chain(set: &'static SensorSet, decimation: f64) -> SensorChain {
    let channels = set.channels_of(&preset_rig());
    let n = channels.len();
    SensorChain::with_stages(
        set,
        channels,
        vec![
            Box::new(Sum(vec![0.0; n])),
            Box::new(MeanSinceLast {
                last: vec![0.0; n],
                decimation,
            }),
        ],
    )
    .expect("a chain of two stages")
}
