//! The signal environment of `realism: lab | engine`
//! ([`crate::config::EnvironmentConfig`]), applied to the housing
//! accelerometers' physical values at every step, before their sensor
//! chain: the transfer path from the bearing (gain and casing modes), then
//! the tonal sources at orders of the rotor angles, the mains hum and the
//! broadband flow noise, added at the housing.

use super::filter::{housing_transmissibility, Cascade, FilterBank};
use super::noise::Xoshiro256PlusPlus;
use super::stage::{Rate, Stage};
use crate::channels::Quantity;
use crate::config::{EnvironmentConfig, RotorName};
use crate::grid::SampleGrid;
use rotor_model::sim::Observation;
use std::f64::consts::TAU;

const ACCELEROMETERS: usize = Quantity::Acceleration.channel_count();

/// Noise streams of the flow noise start here (the sensor noise uses the
/// streams of the channel rows, 0…).
const FLOW_STREAM_BASE: u64 = 64;

/// The environment of one set of housing accelerometers.
#[derive(Debug, Clone)]
pub struct Environment {
    path: Option<FilterBank<ACCELEROMETERS>>,
    gain: f64,
    config: EnvironmentConfig,
    /// Flow noise σ per step, m/s².
    flow_sigma: f64,
    streams: Vec<Xoshiro256PlusPlus>,
    primed: bool,
}

impl Environment {
    /// From its configuration on `grid`, noise streams from `seed`.
    pub fn new(config: &EnvironmentConfig, grid: &SampleGrid, seed: u64) -> Self {
        let fs = grid.step_rate_hz();
        let sections: Vec<_> = config
            .path
            .modes
            .iter()
            .filter(|m| m.enabled)
            .map(|m| housing_transmissibility(m.frequency_hz, m.damping_ratio, fs))
            .collect();
        let path = (!sections.is_empty())
            .then(|| FilterBank::new("transfer_path", Rate::Step, Cascade::new(sections)));
        Self {
            path,
            gain: config.path.gain,
            config: config.clone(),
            // One-sided density d over the step rate's band fs/2.
            flow_sigma: config.flow_noise_density * (0.5 * fs).sqrt(),
            streams: (0..ACCELEROMETERS as u64)
                .map(|c| Xoshiro256PlusPlus::stream(seed, FLOW_STREAM_BASE + c))
                .collect(),
            primed: false,
        }
    }

    /// Turn the accelerometers' physical values at `obs` into what reaches
    /// the housings.
    pub fn apply(&mut self, obs: &Observation, values: &mut [f64]) {
        let values = &mut values[..ACCELEROMETERS];
        for v in values.iter_mut() {
            *v *= self.gain;
        }
        if let Some(path) = &mut self.path {
            if !self.primed {
                path.prime(values);
                self.primed = true;
            }
            path.process(values);
        }
        let mut tonal = [0.0; 2];
        for tone in &self.config.tones {
            let angle = match tone.rotor {
                RotorName::Lp => obs.drive.lp.angle,
                RotorName::Hp => obs.drive.hp.angle,
            };
            // x and y of a housing a quarter period apart.
            let (s, c) = (tone.order * angle).sin_cos();
            tonal[0] += tone.amplitude * s;
            tonal[1] += tone.amplitude * c;
        }
        let hum = &self.config.hum;
        let mut mains = 0.0;
        for k in 1..=hum.harmonics {
            let k = f64::from(k);
            mains += hum.amplitude / k * (TAU * k * hum.frequency_hz * obs.time).sin();
        }
        for (c, (v, rng)) in values.iter_mut().zip(&mut self.streams).enumerate() {
            *v += tonal[c % 2] + mains + self.flow_sigma * rng.standard_normal();
        }
    }

    /// Back to rest (after a simulation reset); noise streams go on.
    pub fn reset(&mut self) {
        if let Some(path) = &mut self.path {
            path.reset();
        }
        self.primed = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{HumConfig, PathConfig, ResonanceConfig, ToneConfig};
    use rotor_model::drive::{DriveState, Kinematics};
    use rotor_model::rig::{DOF, STATE_LEN};

    const DT: f64 = 1.0 / 51_200.0;

    fn quiet() -> EnvironmentConfig {
        EnvironmentConfig {
            path: PathConfig {
                gain: 1.0,
                modes: vec![],
            },
            tones: vec![],
            hum: HumConfig {
                frequency_hz: 50.0,
                amplitude: 0.0,
                harmonics: 1,
            },
            flow_noise_density: 0.0,
        }
    }

    /// Step k at ω1 = 700 rad/s, ω2 = 896 rad/s.
    fn obs(k: u64) -> Observation {
        let t = k as f64 * DT;
        let rotor = |w: f64| Kinematics {
            angle: w * t,
            speed: w,
            accel: 0.0,
        };
        Observation {
            time: t,
            state: [0.0; STATE_LEN],
            accel: [0.0; DOF],
            forces: Default::default(),
            drive: DriveState {
                lp: rotor(700.0),
                hp: rotor(896.0),
            },
        }
    }

    /// Channel `c`'s output over `n` steps of constant input `input`.
    fn run(config: &EnvironmentConfig, input: f64, n: u64, c: usize) -> Vec<f64> {
        let grid = SampleGrid::new(DT, 25_600.0).unwrap();
        let mut env = Environment::new(config, &grid, 3);
        (0..n)
            .map(|k| {
                let mut v = [input; ACCELEROMETERS];
                env.apply(&obs(k), &mut v);
                v[c]
            })
            .collect()
    }

    #[test]
    fn the_path_passes_dc_at_its_gain() {
        // Casing modes are transmissibilities of unit DC gain: a constant
        // leaves the path times the gain, from the first step (primed).
        let mut c = quiet();
        c.path.gain = 0.25;
        c.path.modes = vec![ResonanceConfig {
            enabled: true,
            frequency_hz: 2_500.0,
            damping_ratio: 0.04,
        }];
        for y in run(&c, 2.0, 1000, 1) {
            assert!((y - 0.5).abs() < 1e-9, "{y}");
        }
    }

    #[test]
    fn a_tone_sits_at_its_order_of_the_rotor_speed_with_its_amplitude() {
        // Lock-in at 37·fH over whole periods: amplitude 0.5 on x (sine)
        // and y (cosine), none at a neighbouring order.
        let mut c = quiet();
        c.tones = vec![ToneConfig {
            rotor: RotorName::Hp,
            order: 37.0,
            amplitude: 0.5,
        }];
        let n = 51_200; // 1 s: over 5 000 periods, leakage below 1e-3
        let lock = |y: &[f64], order: f64| {
            let (mut s, mut co) = (0.0, 0.0);
            for (k, v) in y.iter().enumerate() {
                let a = order * 896.0 * k as f64 * DT;
                s += v * a.sin();
                co += v * a.cos();
            }
            2.0 * s.hypot(co) / y.len() as f64
        };
        for channel in [0, 1] {
            let y = run(&c, 0.0, n, channel);
            assert!((lock(&y, 37.0) - 0.5).abs() < 0.005, "{}", lock(&y, 37.0));
            assert!(lock(&y, 36.0) < 0.005);
        }
    }

    #[test]
    fn hum_and_flow_noise_have_their_levels() {
        // Hum: the k-th harmonic at amplitude/k; flow noise: RMS
        // density·√(fs_step/2).
        let mut c = quiet();
        c.hum = HumConfig {
            frequency_hz: 50.0,
            amplitude: 0.2,
            harmonics: 3,
        };
        let y = run(&c, 0.0, 51_200, 2);
        for k in 1..=3 {
            let f = 50.0 * k as f64;
            let (mut s, mut co) = (0.0, 0.0);
            for (i, v) in y.iter().enumerate() {
                let a = std::f64::consts::TAU * f * i as f64 * DT;
                s += v * a.sin();
                co += v * a.cos();
            }
            let amplitude = 2.0 * s.hypot(co) / y.len() as f64;
            assert!(
                (amplitude - 0.2 / k as f64).abs() < 1e-6,
                "{k}: {amplitude}"
            );
        }
        let mut c = quiet();
        c.flow_noise_density = 1e-2;
        let y = run(&c, 0.0, 200_000, 4);
        let rms = (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
        let expected = 1e-2 * (0.5 / DT).sqrt();
        assert!((rms / expected - 1.0).abs() < 0.01, "{rms} vs {expected}");
    }
}
