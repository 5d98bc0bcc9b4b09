//! # rotor_rig: a virtual dual-rotor test rig
//!
//! The physics of `MODEL.md`, with no ROS in it: a low-pressure and a
//! high-pressure rigid rotor joined by an inter-shaft roller bearing whose
//! inner ring may carry a local defect, with squeeze film dampers at the
//! supports.
//!
//! - [`config`] — parameters, presets, validation;
//! - [`model`] — equations of motion, bearing, dampers, speed program;
//! - [`solver`] — RK4;
//! - [`sim`] — the step loop every front end drives;
//! - [`sweep`] — amplitude–frequency curves by continuation;
//! - [`analysis`] — RMS, spectra, peaks, envelope, linearised modes;
//! - [`sensors`] — accelerometer and probe chains, decimation to the output rate;
//! - [`scenario`] — scripted runs (speed segments, dampers, defect onset and
//!   growth) and the ground truth;
//! - [`interface`] — the published messages as plain serde structs;
//! - [`session`] — the tick shared by the node and the recorder.
#![warn(missing_docs)]

pub mod acquisition;
pub mod analysis;
pub mod config;
pub mod interface;
pub mod model;
pub mod scenario;
pub mod sensors;
pub mod session;
pub mod sim;
pub mod solver;
pub mod sweep;
