//! The measurement chain (MODEL.md §5): accelerometers on the three support
//! housings and displacement probes, x and y each, sampled at
//! `acquisition.sample_rate_hz`. The channels are used two ways: the node
//! and the recorder wrap them in `acquisition` channel sets (probes at both
//! discs and the three supports, 10 channels; accelerometers at the three
//! housings, 6), and [`SensorBank`] bundles the three supports' twelve for
//! offline use (`rotor-rig envelope`).
//!
//! The simulation advances by fixed steps dt; the output rate is
//! fs = 1/(D·dt) with a whole decimation factor D (2 by default:
//! 51.2 kHz steps, 25.6 kHz samples). Each channel is fed the physical
//! value at every step and emits every D-th processed value
//! ([`Channel::push`]). What "processed" means is set by `sensors:` in the
//! configuration ([`SensorsConfig`]):
//!
//! - accelerometer (output m/s²): housing resonance (5 kHz, ζ = 0.03) →
//!   sensitivity (100 mV/g) → white noise (5 µg/√Hz) → IEPE high-pass
//!   (0.5 Hz, first order) → anti-alias Butterworth (order 12, corner
//!   0.45·fs = 11.52 kHz) → every D-th value → 24-bit ADC over ±5 V (clip,
//!   quantize; LSB = 10 V/2²⁴ = 0.596 µV) → divided by the sensitivity;
//! - probe (output m, the gap): gap (1.25 mm) + displacement → white noise
//!   (1 nm/√Hz) → the same anti-alias filter → every D-th value → clip to
//!   the linear range [0.25, 2.25] mm.
//!
//! Noise of density ρ is added at the step rate with σ = ρ·√(1/(2·dt)) per
//! step, so its one-sided PSD at the output is ρ² across the anti-alias
//! pass band. Each channel's noise is its own stream of one seed
//! (`sensors.seed`), so runs are reproducible sample for sample.
//!
//! [`SensorBank`] holds the supports' twelve channels; feed it after every
//! step (`push(sim.last_step_start(), &sim.rig)` avoids the extra
//! evaluation that [`SensorBank::sample`] makes):
//!
//! ```
//! use rotor_rig::config::RigConfig;
//! use rotor_rig::sensors::SensorBank;
//! use rotor_rig::sim::Simulation;
//!
//! let config = RigConfig::preset("defect", &[]).unwrap();
//! let mut sim = Simulation::new(&config);
//! let mut sensors = SensorBank::new(&config).unwrap();
//! let mut frames = Vec::new();
//! for _ in 0..64 {
//!     sim.step().unwrap();
//!     if let Some(frame) = sensors.sample(&sim) {
//!         frames.push(frame);
//!     }
//! }
//! assert_eq!(frames.len(), 32); // 25.6 kHz from 51.2 kHz steps
//! ```

mod channel;
mod config;
pub mod filter;
pub mod noise;

pub use channel::{
    noise_sigma, AccelerometerChannel, Adc, Channel, IdealChannel, ProbeChannel, Timing,
};
pub use config::{
    AccelerometerConfig, AdcConfig, AntiAliasConfig, HighPassConfig, NoiseConfig, ProbeConfig,
    ResonanceConfig, SensorConfigError, SensorKind, SensorsConfig, STANDARD_GRAVITY,
};

use crate::config::RigConfig;
use crate::model::{Rig, DOF};
use crate::sim::{Observation, Simulation};

/// The supports carrying sensors, in support order (1, 2, 3).
pub const SUPPORTS: [&str; 3] = ["lp_front", "lp_rear", "hp_front"];
/// The axes of each sensor pair.
pub const AXES: [&str; 2] = ["x", "y"];
/// Unit of the accelerometer channels.
pub const ACCEL_UNIT: &str = "m/s^2";
/// Unit of the probe channels.
pub const PROBE_UNIT: &str = "m";

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Housing acceleration.
    Acceleration,
    /// Shaft displacement (gap).
    Displacement,
}

/// The noise stream of a channel: accelerometers 0 … 5, probes 6 … 11,
/// as 2·support + axis within each.
pub fn channel_index(quantity: Quantity, support: usize, axis: usize) -> u64 {
    let base = match quantity {
        Quantity::Acceleration => 0,
        Quantity::Displacement => 6,
    };
    (base + 2 * support + axis) as u64
}

/// All channels' samples at one output instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFrame {
    /// Simulated time of the sample, s.
    pub time: f64,
    /// Accelerometer readings, m/s², `[support][axis]`.
    pub accel: [[f64; 2]; 3],
    /// Probe readings, m, `[support][axis]`.
    pub probe: [[f64; 2]; 3],
}

/// A channel of either kind.
#[derive(Debug, Clone)]
enum AnyChannel<T> {
    Ideal(IdealChannel),
    Real(T),
}

impl<T: Channel> AnyChannel<T> {
    #[inline]
    fn push(&mut self, physical: f64) -> Option<f64> {
        match self {
            AnyChannel::Ideal(c) => c.push(physical),
            AnyChannel::Real(c) => c.push(physical),
        }
    }

    fn reset(&mut self) {
        match self {
            AnyChannel::Ideal(c) => c.reset(),
            AnyChannel::Real(c) => c.reset(),
        }
    }
}

/// Samples that hit the end of their range, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ClipCounts {
    /// Accelerometers, `[support][axis]`.
    pub accel: [[u64; 2]; 3],
    /// Probes, `[support][axis]`.
    pub probe: [[u64; 2]; 3],
}

impl ClipCounts {
    /// All clipped samples.
    pub fn total(&self) -> u64 {
        self.accel.iter().chain(&self.probe).flatten().sum()
    }
}

/// The twelve channels of the rig.
#[derive(Debug, Clone)]
pub struct SensorBank {
    accel: [[AnyChannel<AccelerometerChannel>; 2]; 3],
    probe: [[AnyChannel<ProbeChannel>; 2]; 3],
    timing: Timing,
}

impl SensorBank {
    /// The channels of a configuration (its `sensors`, `solver.time_step`
    /// and `acquisition.sample_rate_hz`).
    ///
    /// # Errors
    ///
    /// The first broken rule of [`SensorsConfig::check`] (a configuration
    /// loaded through `RigConfig` has passed it already).
    pub fn new(config: &RigConfig) -> Result<Self, SensorConfigError> {
        let s = &config.sensors;
        s.check(config.acquisition.sample_rate_hz)?;
        let timing = Timing::new(config.solver.time_step, config.acquisition.sample_rate_hz);
        let accel = std::array::from_fn(|i| {
            std::array::from_fn(|axis| match s.kind {
                SensorKind::Ideal => AnyChannel::Ideal(IdealChannel::new(timing)),
                SensorKind::Realistic => AnyChannel::Real(AccelerometerChannel::new(
                    &s.accelerometers,
                    &s.anti_alias,
                    timing,
                    s.seed,
                    channel_index(Quantity::Acceleration, i, axis),
                )),
            })
        });
        let probe = std::array::from_fn(|i| {
            std::array::from_fn(|axis| match s.kind {
                SensorKind::Ideal => AnyChannel::Ideal(IdealChannel::new(timing)),
                SensorKind::Realistic => AnyChannel::Real(ProbeChannel::new(
                    &s.probes,
                    &s.anti_alias,
                    timing,
                    s.seed,
                    channel_index(Quantity::Displacement, i, axis),
                )),
            })
        });
        Ok(Self {
            accel,
            probe,
            timing,
        })
    }

    /// The sampling grid.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Output rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.timing.sample_rate_hz()
    }

    /// Feed one step's observation (taken after the step, so pushes come at
    /// t = dt, 2dt, …: frames at t = D·dt, 2D·dt, … = 1/fs, 2/fs, …). The
    /// accelerometers read `rig`'s support points in `observation.accel`,
    /// the probes in `observation.state`.
    pub fn push(&mut self, observation: &Observation, rig: &Rig) -> Option<SensorFrame> {
        let q = &observation.state[..DOF];
        let mut frame = SensorFrame {
            time: observation.time,
            accel: [[0.0; 2]; 3],
            probe: [[0.0; 2]; 3],
        };
        let mut emitted = false;
        for (i, support) in rig.supports.iter().enumerate() {
            let (ax, ay) = support.point.of(&observation.accel);
            let (x, y) = support.point.of(q);
            for (axis, (a, d)) in [(ax, x), (ay, y)].into_iter().enumerate() {
                if let Some(v) = self.accel[i][axis].push(a) {
                    frame.accel[i][axis] = v;
                    emitted = true;
                }
                if let Some(v) = self.probe[i][axis].push(d) {
                    frame.probe[i][axis] = v;
                }
            }
        }
        emitted.then_some(frame)
    }

    /// [`Self::push`] of the simulation's present observation.
    pub fn sample(&mut self, sim: &Simulation) -> Option<SensorFrame> {
        self.push(&sim.observe(), &sim.rig)
    }

    /// [`Channel::reset`] every channel (after a simulation reset): the
    /// next push primes the filters again and starts a new sample count.
    pub fn reset(&mut self) {
        for c in self.accel.iter_mut().flatten() {
            c.reset();
        }
        for c in self.probe.iter_mut().flatten() {
            c.reset();
        }
    }

    /// Samples clipped so far (always zero for ideal channels).
    pub fn clipped(&self) -> ClipCounts {
        let mut counts = ClipCounts::default();
        for i in 0..3 {
            for axis in 0..2 {
                if let AnyChannel::Real(c) = &self.accel[i][axis] {
                    counts.accel[i][axis] = c.clipped();
                }
                if let AnyChannel::Real(c) = &self.probe[i][axis] {
                    counts.probe[i][axis] = c.clipped();
                }
            }
        }
        counts
    }
}
