//! # rotor_model: the physics of the virtual dual-rotor rig
//!
//! A low-pressure and a high-pressure rigid rotor joined by an inter-shaft
//! roller bearing whose races may carry local defects, with squeeze film
//! dampers at the supports (docs/PHYSICS.md gives the equations).
//!
//! - [`config`] — the physical parameters, presets and their validation;
//! - [`rig`] — the equations of motion ([`Rig`]), built once from a
//!   configuration and immutable;
//! - [`bearing`], [`damper`], [`drive`]: the inter-shaft bearing, the
//!   squeeze film dampers, the speed program;
//! - [`linear`], [`frequencies`]: the linear part as matrices, the
//!   bearing's characteristic frequencies;
//! - [`fastmath`] — the hot path's cheaper functions (the contact power
//!   δ^(10/9), rotating phasors), each with a tested error bound;
//! - [`solver`] — RK4;
//! - [`sim`] — the plant state (state, clock, speed program, damper
//!   switches) and one step of it;
//! - [`command`] — the one command type every front end sends, with its one
//!   validation;
//! - [`input_file`] — the bounded reader of every user file (rig, scenario,
//!   campaign): regular files up to a stated size.
//!
//! This crate owns the physics and may import nothing of the rig's other
//! crates, and no I/O, DDS, async, plotting or CLI crate.
#![warn(missing_docs)]

pub mod bearing;
pub mod command;
pub mod config;
pub mod damper;
pub mod drive;
pub mod fastmath;
pub mod frequencies;
pub mod input_file;
pub mod linear;
pub mod positions;
pub mod rig;
pub mod sim;
pub mod slip;
pub mod solver;
pub mod wide;

pub use positions::{PerSupport, SupportPosition, MAX_SUPPORTS, POSITIONS};
pub use rig::{coord, DrivePhases, Forces, Rig, Rotor, ShaftPoint, State, Support, DOF, STATE_LEN};
pub use sim::steps_in;
