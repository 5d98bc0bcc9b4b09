//! # rotor_session: the one step loop of the virtual rig
//!
//! - [`setup`] — a whole rig file (the model's sections, the measurement's
//!   and the live run's), read and checked in one place;
//! - [`step_loop`] — [`StepLoop`], the one step loop (commands at the top
//!   of each step, then the step, then the observer);
//! - [`session`] — [`RigSession`], the tick that the node and the recorder
//!   drive: the step loop with the acquisition as its observer, the state
//!   schedule and the clock; finished messages go to an [`Outputs`] sink;
//! - [`amplitude`] — the running disc amplitudes of the node's status line;
//! - [`interface`] — the published messages as plain serde structs;
//! - [`diagnosis`] — the messages of the diagnosis loop (truth, fault
//!   reports, score) and their scoring view ([`rotor_scoring`]);
//! - [`sweep`] — amplitude–frequency curves by continuation.
//!
//! May import every library crate of the rig, and no DDS, async, plotting
//! or CLI crate.
#![warn(missing_docs)]

pub mod amplitude;
pub mod diagnosis;
pub mod interface;
pub mod session;
pub mod setup;
pub mod step_loop;
pub mod sweep;

pub use amplitude::{AmplitudeMeter, Amplitudes};
pub use session::{Outputs, RigSession, SessionError, StateExtras};
pub use setup::{BlowUpAction, NodeBound, NodeConfig, RigSetup};
pub use step_loop::{LoopError, StepLoop};
