//! The sensor chains (PHYSICS.md §5): one [`Stage`] interface for every
//! filter, noise and converter stage, a factory per kind, and the chain of
//! each channel set composed from them ([`SensorChain`]), run on all the
//! set's channels at once; the keyphasors' pulses ([`keyphasor`]).
//! [`SensorBank`] reads every set sample by sample
//! for offline use (`rotor-rig envelope`); the node and the recorder use
//! the same chains through [`crate::acquisition::Acquisition`].
//!
//! The simulation advances by fixed steps dt; the output rate is
//! fs = 1/(D·dt) with a whole decimation factor D (2 by default: 51.2 kHz
//! steps, 25.6 kHz samples; [`crate::grid::SampleGrid`]). What a chain is
//! made of is set by `sensors:` in the configuration
//! ([`crate::config::SensorsConfig`]):
//!
//! - accelerometer (output m/s²): at the step rate, housing resonance
//!   (5 kHz, ζ = 0.03) → anti-alias Butterworth (order 12, corner
//!   0.45·fs = 11.52 kHz); every D-th value; at the sample rate, white
//!   noise (5 µg/√Hz) → IEPE high-pass (0.5 Hz, first order) → 24-bit ADC
//!   over ±5 V behind the sensitivity (100 mV/g: clip, quantize with
//!   LSB = 10 V/2²⁴ = 0.596 µV, back to m/s²);
//! - probe (output m, the gap): at the step rate, the same anti-alias
//!   filter on the displacement; every D-th value; at the sample rate, the
//!   gap (1.25 mm) added → white noise (1 nm/√Hz) → clip to the linear
//!   range of 0.25 … 2.25 mm.
//!
//! Linear stages commute, so these orders give the same signal as the
//! physical one (noise → high-pass → anti-alias, gap before the filter)
//! while running as little as possible at the step rate: only what must
//! see the content above the output Nyquist frequency. The noise keeps its
//! density over the pass band ([`noise`] argues it and the tests measure
//! it); each channel's noise is its own stream of `sensors.seed`, so runs
//! are reproducible sample for sample.
//!
//! Cost of the default realistic chain, 16 channels at 51.2 kHz steps
//! (`benches/feed.rs`, `Acquisition::feed` per step, one core shared with
//! other work): ≈ 150 ns per step against ≈ 540 ns for the former
//! channel-by-channel chains measured in the same session; 2 250 against
//! 4 925 instructions per step (`examples/feed_cost.rs` under callgrind).
//! The acquisition reads each step's values at once but runs the chains
//! over runs of up to 64 steps ([`crate::acquisition::CHUNK_ROWS`],
//! [`Stage::process_rows`]): each filter section then keeps its state in
//! registers through the run instead of loading and storing it every
//! step, and each stage is dispatched once per run, with the same samples
//! bit for bit: 1 726 instead of 2 128 instructions per step (same
//! example; the anti-alias and housing filters 365 of them, four channels
//! per AVX2 instruction). Since then (2026-12-21: the picks read a pair
//! of coordinates per two-lane operation; offset and converter run whole
//! rows in lanes of four) 1 269 against 1 368 before, counted as
//! `feed_cost 200000` less `feed_cost 0`.
//!
//! ```
//! use rotor_measurement::config::{AcquisitionConfig, SensorsConfig};
//! use rotor_measurement::sensors::SensorBank;
//! use rotor_model::config::RigConfig;
//! use rotor_model::sim::Simulation;
//!
//! let config = RigConfig::preset("defect", &[]).unwrap();
//! let mut sim = Simulation::new(&config);
//! let mut sensors = SensorBank::new(
//!     config.solver.time_step,
//!     &AcquisitionConfig::default(),
//!     &SensorsConfig::default(),
//!     &config,
//! )
//! .unwrap();
//! let mut frames = Vec::new();
//! for _ in 0..64 {
//!     sim.step().unwrap();
//!     if let Some(frame) = sensors.sample(&sim) {
//!         frames.push(frame);
//!     }
//! }
//! assert_eq!(frames.len(), 32); // 25.6 kHz from 51.2 kHz steps
//! ```

pub mod adc;
mod bank;
mod chain;
pub mod environment;
pub mod filter;
pub mod keyphasor;
pub mod noise;
mod stage;
pub mod transfer_path;

pub use bank::{ClipCounts, SensorBank, SensorFrame};
pub use chain::{configured_chains, ChainError, Front, SensorChain};
pub(crate) use stage::in_lanes;
pub use stage::{Rate, Row, Stage};
