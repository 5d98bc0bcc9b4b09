//! Time integration.
//!
//! Fixed-step classical Runge–Kutta (RK4) is the workhorse: the contact
//! kinks of the bearing and the damper walls keep an adaptive scheme's steps
//! as small as a fixed one's (a prototype measured an adaptive Dormand–Prince
//! gaining nothing), and a fixed step gives the sensors a fixed sample grid.

pub mod rk4;

pub use rk4::{Rk4, Stage};
