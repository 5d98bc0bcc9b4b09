//! Declaring a node's parameters, then serving them.

use std::sync::{Arc, Mutex};

use ros2_client::{Node, NodeOptions, ParameterValue};
use tokio::sync::{mpsc, oneshot};

use super::descriptor::{Declaration, Descriptor};
use super::server::{ParameterServer, SET_QUEUE};
use super::services::Servers;
use super::store::{Entry, ReadOnlyReason, Store};
use super::{ParameterError, USE_SIM_TIME};

/// The parameters a node declares, before the node exists.
pub struct ParameterSet {
    declarations: Vec<Declaration>,
    read_only_reason: Box<ReadOnlyReason>,
}

impl Default for ParameterSet {
    fn default() -> Self {
        Self::new()
    }
}

impl ParameterSet {
    /// No parameters yet (`use_sim_time` is added by [`Self::serve`] if
    /// not declared).
    pub fn new() -> Self {
        Self {
            declarations: Vec::new(),
            read_only_reason: Box::new(|name, _| {
                format!("Trying to set a read-only parameter: {name}.")
            }),
        }
    }

    /// Declare a parameter (a later declaration of the same name wins).
    pub fn declare(
        &mut self,
        name: impl Into<String>,
        value: ParameterValue,
        descriptor: Descriptor,
    ) {
        let name = name.into();
        self.declarations.retain(|d| d.name != name);
        self.declarations.push(Declaration {
            name,
            value,
            descriptor,
        });
    }

    /// Word read-only refusals with `reason(name, value asked)` instead of
    /// rclcpp's text.
    pub fn read_only_reason(
        mut self,
        reason: impl Fn(&str, &ParameterValue) -> String + Send + Sync + 'static,
    ) -> Self {
        self.read_only_reason = Box::new(reason);
        self
    }

    /// The declarations so far.
    pub fn declarations(&self) -> &[Declaration] {
        &self.declarations
    }

    /// `options` with every parameter declared in ros2-client's store (it
    /// publishes `/parameter_events` for them) and its own parameter
    /// services off (these are served by [`Self::serve`]).
    pub fn node_options(&self, mut options: NodeOptions) -> NodeOptions {
        for d in &self.declarations {
            options = options.declare_parameter(&d.name, d.value.clone());
        }
        options.start_parameter_services(false)
    }

    /// Create the six parameter services of `node` (whose options came from
    /// [`Self::node_options`]) and serve them on the tokio runtime.
    pub fn serve(mut self, node: &mut Node) -> Result<ParameterServer, ParameterError> {
        if !self.declarations.iter().any(|d| d.name == USE_SIM_TIME) {
            let value = node
                .get_parameter(USE_SIM_TIME)
                .unwrap_or(ParameterValue::Boolean(false));
            self.declare(
                USE_SIM_TIME,
                value,
                Descriptor::new("follow /clock instead of the system clock").read_only(),
            );
        }
        let entries = self
            .declarations
            .into_iter()
            .map(|d| {
                (
                    d.name,
                    Entry {
                        value: d.value,
                        descriptor: d.descriptor,
                    },
                )
            })
            .collect();
        let store = Arc::new(Mutex::new(Store {
            entries,
            read_only_reason: self.read_only_reason,
            watchers: Vec::new(),
        }));
        let servers = Servers::create(node)?;
        let (set_tx, set_rx) = mpsc::channel(SET_QUEUE);
        let set_tx_owner = set_tx.clone();
        let (stop_tx, stop_rx) = oneshot::channel();
        // A thread of its own: the endpoints are Send but not Sync, and the
        // reading services then answer even while the owner's runtime is
        // saturated by its own work.
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(ParameterError::Runtime)?;
        let shared = Arc::clone(&store);
        let thread = std::thread::Builder::new()
            .name("parameter-services".into())
            .spawn(move || runtime.block_on(servers.run(shared, set_tx, stop_rx)))
            .map_err(ParameterError::Runtime)?;
        Ok(ParameterServer {
            store,
            sets: set_rx,
            sets_in: set_tx_owner,
            stop: Some(stop_tx),
            thread: Some(thread),
        })
    }
}
