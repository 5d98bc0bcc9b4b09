//! # rotor_analysis: post-processing of the rig's signals
//!
//! May import `rotor_model` and nothing else of the rig, and no DDS, async,
//! plotting or CLI crate.
//!
//! Post-processing: vibration amplitude, spectra, peaks, envelope analysis,
//! and the linearised modes of the rig.
#![warn(missing_docs)]

pub mod envelope;
pub mod fault_lines;
pub mod modes;
pub mod peaks;
pub mod rms;
pub mod spectrum;
