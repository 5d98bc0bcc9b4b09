//! # rotor_analysis: post-processing of the rig's signals
//!
//! May import `rotor_model` and nothing else of the rig, and no DDS, async,
//! plotting or CLI crate.
//!
//! Post-processing: vibration amplitude, spectra, peaks, envelope analysis
//! (plain, and the diagnosis procedure of an engine: cepstral
//! pre-whitening, the kurtogram and the squared envelope), computed order
//! tracking and synchronous averaging from a keyphasor's pulses (and the
//! engine's procedure at a varying speed on them), and the linearised
//! modes of the rig.
#![warn(missing_docs)]

pub mod band;
pub mod envelope;
pub mod fault_lines;
pub mod kurtogram;
pub mod modes;
pub mod order;
pub mod peaks;
pub mod procedure;
pub mod rms;
pub mod spectrum;
pub mod tracked;
pub mod whitening;
