//! Post-processing: vibration amplitude, spectra, peaks, envelope analysis,
//! and the linearised modes of the rig.

pub mod envelope;
pub mod modes;
pub mod peaks;
pub mod rms;
pub mod spectrum;
