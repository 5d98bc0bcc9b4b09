//! # rotor_measurement: what the rig's sensors make of its motion
//!
//! - [`sets`] — the sensor-set table (name and topic, frame, unit, channels,
//!   reading, chain): every set the rig publishes;
//! - [`channels`] — each set's channels on a rig's supports (names,
//!   locations, data indices, noise streams);
//! - [`grid`] — the one checked sample grid (step rate, decimation, sample
//!   rate) and [`clock`], its exact timestamps;
//! - [`sensors`] — the sensor-chain stages (one [`sensors::Stage`]
//!   interface: filters, noise, converters), the chain of each set built
//!   from them, and [`sensors::SensorBank`] for offline use;
//! - [`acquisition`] — the channel sets the node and the recorder publish,
//!   in blocks on the exact sample grid;
//! - [`config`] — the `acquisition` and `sensors` sections of a rig file.
//!
//! Measurement is fed observations of the model (`rotor_model::sim::Observation`)
//! and never steps anything. It may import `rotor_model` and nothing else of
//! the rig, and no DDS, async, plotting or CLI crate.
#![warn(missing_docs)]

pub mod acquisition;
pub mod channels;
pub mod clock;
pub mod config;
pub mod grid;
pub mod sensors;
pub mod sets;

pub use acquisition::{Acquisition, AcquisitionError, Block, ChannelSet};
pub use channels::{Axis, ChannelSpec, Location};
pub use clock::SampleClock;
pub use grid::{GridError, SampleGrid};
pub use sensors::{SensorBank, SensorChain, SensorFrame, Stage};
pub use sets::SensorSet;
