//! ROS 2 parameters with real descriptors, served by the node itself.
//!
//! ros2-client 0.12's built-in parameter services answer
//! `describe_parameters` with the type only (its `ParameterStore` keeps
//! values, no descriptors, and `NodeOptions` has no way to pass any), and
//! its request readers keep only the last request, so calls that arrive
//! together can go unanswered. This module therefore switches those
//! services off and serves the six `rcl_interfaces` services itself
//! (`list_parameters`, `get_parameters`, `get_parameter_types`,
//! `describe_parameters`, `set_parameters`, `set_parameters_atomically`),
//! with a name, type, description, `read_only` and a floating point or
//! integer range per parameter, as rclcpp does.
//!
//! Reading services are answered at once from a shared store. A set is
//! checked here for what the descriptors say (declared, same type, not read
//! only, in range) and then handed to the parameter's owner (the node's
//! loop, through [`ParameterServer::next_set`] and
//! [`SetRequest::answer`]), which judges it against its state and applies
//! it before the answer leaves: a set answered successful has been applied,
//! and a refusal carries the owner's reason. ros2-client's own store is
//! kept equal to this one, so that `/parameter_events` reports every change
//! (its publisher is private to ros2-client).
//!
//! The parts: [`descriptor`] (what a parameter is), `store` (the values and
//! the descriptors' verdict), [`set`] (declaring, then serving), `services`
//! (the six services' thread), `replies` (pacing the set replies) and
//! [`server`] (the owner's side: sets to judge, its own updates).

use ros2_client::{CreateError, ParameterValue};

pub mod descriptor;
mod replies;
pub mod server;
mod services;
pub mod set;
mod store;

pub use descriptor::{Declaration, Descriptor, Range};
pub use server::{ParameterServer, RemoteParameters, SetRequest, WATCH_QUEUE};
pub use set::ParameterSet;
pub use store::ReadOnlyReason;

/// The name every ROS 2 node declares for its time source.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// What can go wrong between the node and its parameters.
#[derive(Debug, thiserror::Error)]
pub enum ParameterError {
    /// A service could not be created.
    #[error("parameter service {service}: {source}")]
    Service {
        /// The service name.
        service: String,
        /// Why.
        source: CreateError,
    },
    /// A service name that ROS does not allow.
    #[error("parameter service name under {node}: {reason}")]
    Name {
        /// The node's fully qualified name.
        node: String,
        /// Why.
        reason: String,
    },
    /// The services' thread or runtime could not start.
    #[error("parameter services: {0}")]
    Runtime(std::io::Error),
    /// The owner updated a parameter that was never declared.
    #[error("parameter `{0}` is not declared")]
    Undeclared(String),
    /// The owner updated a parameter with a value of another type.
    #[error("parameter `{name}` is {declared}, not {given}")]
    Type {
        /// The parameter.
        name: String,
        /// Its declared type.
        declared: &'static str,
        /// The type given.
        given: &'static str,
    },
}

/// The owner of some parameters: judges and applies the sets that passed
/// the descriptors' checks. Both run in the owner's own task, between its
/// other work, so a set sees (and changes) the state as it stands.
pub trait ParameterOwner {
    /// An accepted change, ready to apply.
    type Change;

    /// Judge setting `name` to `value` (declared, of its type, not read
    /// only, in range) without changing anything; the error is the reason
    /// the peer gets.
    fn check(&mut self, name: &str, value: &ParameterValue) -> Result<Self::Change, String>;

    /// Apply what [`Self::check`] accepted (at once, or queued for the
    /// owner's next step). An error here refuses the set; it should not
    /// happen for a change `check` accepted just before.
    fn apply(&mut self, name: &str, change: Self::Change) -> Result<(), String>;
}
