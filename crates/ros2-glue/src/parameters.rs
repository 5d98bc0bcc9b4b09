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

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};

use futures::stream::{FuturesUnordered, StreamExt};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};
use ros2_client::{
    CreateError, Name, Node, NodeOptions, ParameterValue, Server, ServiceMapping, ServiceTypeName,
};
use tokio::sync::{mpsc, oneshot};

use crate::qos;

/// The name every ROS 2 node declares for its time source.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// Bounds of a numeric parameter, as `rcl_interfaces/ParameterDescriptor`
/// states them (`step` 0: any value in between).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `floating_point_range`, for a double.
    Floating {
        /// Smallest value.
        from: f64,
        /// Largest value.
        to: f64,
        /// Granularity from `from` (0: none).
        step: f64,
    },
    /// `integer_range`, for an integer.
    Integer {
        /// Smallest value.
        from: i64,
        /// Largest value.
        to: i64,
        /// Granularity from `from` (0: none).
        step: u64,
    },
}

impl Range {
    /// A continuous double range.
    pub fn floating(from: f64, to: f64) -> Self {
        Range::Floating {
            from,
            to,
            step: 0.0,
        }
    }

    /// Why `value` is outside, or `None` when it is inside (or not a number
    /// of this range's kind, which the type check catches).
    fn violation(&self, name: &str, value: &ParameterValue) -> Option<String> {
        match (*self, value) {
            (Range::Floating { from, to, step }, ParameterValue::Double(v)) => {
                let v = *v;
                let inside = v >= from && v <= to;
                let on_step = step <= 0.0 || {
                    let k = ((v - from) / step).round();
                    (from + k * step - v).abs() <= 1e-9 * step.max(v.abs())
                };
                if !v.is_finite() {
                    Some(format!(
                        "`{name}` = {v} must be finite, >= {from} and <= {to}"
                    ))
                } else if !inside {
                    Some(format!(
                        "`{name}` = {v} is out of range: must be >= {from} and <= {to}"
                    ))
                } else if !on_step {
                    Some(format!(
                        "`{name}` = {v} is not on the steps of {step} from {from}"
                    ))
                } else {
                    None
                }
            }
            (Range::Integer { from, to, step }, ParameterValue::Integer(v)) => {
                let v = *v;
                if v < from || v > to {
                    Some(format!(
                        "`{name}` = {v} is out of range: must be >= {from} and <= {to}"
                    ))
                } else if step > 0 && (i128::from(v) - i128::from(from)) % i128::from(step) != 0 {
                    Some(format!(
                        "`{name}` = {v} is not on the steps of {step} from {from}"
                    ))
                } else {
                    None
                }
            }
            _ => None,
        }
    }
}

/// What `ros2 param describe` shows of a parameter besides its name and
/// type.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Descriptor {
    /// What it is for.
    pub description: String,
    /// Rules a range cannot express (plain text).
    pub additional_constraints: String,
    /// Set once at start, refused afterwards.
    pub read_only: bool,
    /// Bounds of a number.
    pub range: Option<Range>,
}

impl Descriptor {
    /// A settable parameter described by `description`.
    pub fn new(description: impl Into<String>) -> Self {
        Self {
            description: description.into(),
            ..Self::default()
        }
    }

    /// Read-only from now on.
    pub fn read_only(mut self) -> Self {
        self.read_only = true;
        self
    }

    /// With bounds.
    pub fn range(mut self, range: Range) -> Self {
        self.range = Some(range);
        self
    }

    /// With further rules in words.
    pub fn constraints(mut self, text: impl Into<String>) -> Self {
        self.additional_constraints = text.into();
        self
    }
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Declaration {
    /// Its name (dots separate namespaces, as in rclcpp).
    pub name: String,
    /// Its value at start; the type is fixed by it.
    pub value: ParameterValue,
    /// Its descriptor.
    pub descriptor: Descriptor,
}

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

fn type_name(v: &ParameterValue) -> &'static str {
    match v {
        ParameterValue::NotSet => "not set",
        ParameterValue::Boolean(_) => "bool",
        ParameterValue::Integer(_) => "integer",
        ParameterValue::Double(_) => "double",
        ParameterValue::String(_) => "string",
        ParameterValue::ByteArray(_) => "byte array",
        ParameterValue::BooleanArray(_) => "bool array",
        ParameterValue::IntegerArray(_) => "integer array",
        ParameterValue::DoubleArray(_) => "double array",
        ParameterValue::StringArray(_) => "string array",
    }
}

fn same_type(a: &ParameterValue, b: &ParameterValue) -> bool {
    std::mem::discriminant(a) == std::mem::discriminant(b)
}

struct Entry {
    value: ParameterValue,
    descriptor: Descriptor,
}

/// How a read-only refusal is worded (name, value asked for).
pub type ReadOnlyReason = dyn Fn(&str, &ParameterValue) -> String + Send + Sync;

struct Store {
    entries: BTreeMap<String, Entry>,
    read_only_reason: Box<ReadOnlyReason>,
}

impl Store {
    /// The descriptors' verdict on one set: `None` when it may go to the
    /// owner.
    fn precheck(&self, name: &str, value: &ParameterValue) -> Option<String> {
        let Some(e) = self.entries.get(name) else {
            return Some(format!(
                "parameter '{name}' cannot be set because it was not declared"
            ));
        };
        if matches!(value, ParameterValue::NotSet) {
            return Some(format!("parameter '{name}' cannot be unset"));
        }
        if !same_type(&e.value, value) {
            return Some(format!(
                "Wrong parameter type, parameter {name} is of type {}, setting it to {} is not allowed.",
                type_name(&e.value),
                type_name(value)
            ));
        }
        if e.descriptor.read_only {
            return Some((self.read_only_reason)(name, value));
        }
        e.descriptor.range.and_then(|r| r.violation(name, value))
    }

    fn describe(&self, name: &str) -> raw::ParameterDescriptor {
        let mut d = raw::ParameterDescriptor {
            name: name.to_string(),
            r#type: raw::ParameterType::NOT_SET,
            description: String::new(),
            additional_constraints: String::new(),
            read_only: false,
            dynamic_typing: false,
            floating_point_range: Vec::new(),
            integer_range: Vec::new(),
        };
        if let Some(e) = self.entries.get(name) {
            d.r#type = e.value.to_parameter_type() as u8;
            d.description = e.descriptor.description.clone();
            d.additional_constraints = e.descriptor.additional_constraints.clone();
            d.read_only = e.descriptor.read_only;
            match e.descriptor.range {
                Some(Range::Floating { from, to, step }) => {
                    d.floating_point_range.push(raw::FloatingPointRange {
                        from_value: from,
                        to_value: to,
                        step,
                    })
                }
                Some(Range::Integer { from, to, step }) => {
                    d.integer_range.push(raw::IntegerRange {
                        from_value: from,
                        to_value: to,
                        step: i64::try_from(step).unwrap_or(i64::MAX),
                    })
                }
                None => {}
            }
        }
        d
    }

    /// rclcpp's `list_parameters`: with no prefixes, names with fewer than
    /// `depth` dots (0: any); else names equal to a prefix or under
    /// `prefix.` within `depth` further levels; `prefixes` are the distinct
    /// namespaces of the names listed.
    fn list(&self, prefixes: &[String], depth: u64) -> ListParametersResult {
        let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
        let mut out = ListParametersResult {
            names: Vec::new(),
            prefixes: Vec::new(),
        };
        for name in self.entries.keys() {
            let all = prefixes.is_empty() && within(name);
            let under = prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|rest| rest.strip_prefix('.'))
                        .is_some_and(|rest| within(&format!(".{rest}")))
            });
            if all || under {
                out.names.push(name.clone());
                if let Some((ns, _)) = name.rsplit_once('.') {
                    if !out.prefixes.iter().any(|p| p == ns) {
                        out.prefixes.push(ns.to_string());
                    }
                }
            }
        }
        out
    }
}

fn lock(store: &Mutex<Store>) -> MutexGuard<'_, Store> {
    // A panic while holding the lock leaves plain data behind: keep serving.
    store.lock().unwrap_or_else(|p| p.into_inner())
}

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
        }));
        let servers = Servers::create(node)?;
        let (set_tx, set_rx) = mpsc::channel(SET_QUEUE);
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
            stop: Some(stop_tx),
            thread: Some(thread),
        })
    }
}

/// Sets waiting for the owner; beyond this the service task waits (it
/// keeps reading, so nothing is lost, only delayed).
const SET_QUEUE: usize = 64;

/// The running parameter services of a node, and its side of the sets.
pub struct ParameterServer {
    store: Arc<Mutex<Store>>,
    sets: mpsc::Receiver<SetRequest>,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl ParameterServer {
    /// The next set that passed the descriptors' checks, for the owner to
    /// [answer](SetRequest::answer); `None` once the services have stopped.
    pub async fn next_set(&mut self) -> Option<SetRequest> {
        self.sets.recv().await
    }

    /// A set waiting now, if any (the owner's non-blocking poll).
    pub fn try_next_set(&mut self) -> Option<SetRequest> {
        self.sets.try_recv().ok()
    }

    /// The value of `name` now.
    pub fn get(&self, name: &str) -> Option<ParameterValue> {
        lock(&self.store).entries.get(name).map(|e| e.value.clone())
    }

    /// The owner's own change of a parameter (one that mirrors state which
    /// changed by other means), published on `/parameter_events` when the
    /// value differs. Descriptors do not apply: read-only parameters may
    /// follow the state they show.
    pub fn update(
        &self,
        node: &Node,
        name: &str,
        value: ParameterValue,
    ) -> Result<bool, ParameterError> {
        {
            let mut s = lock(&self.store);
            let e = s
                .entries
                .get_mut(name)
                .ok_or_else(|| ParameterError::Undeclared(name.to_string()))?;
            if !same_type(&e.value, &value) {
                return Err(ParameterError::Type {
                    name: name.to_string(),
                    declared: type_name(&e.value),
                    given: type_name(&value),
                });
            }
            if e.value == value {
                return Ok(false);
            }
            e.value = value.clone();
        }
        mirror(node, name, value);
        Ok(true)
    }

    /// Stop the services and wait until they are gone (before the node is
    /// dropped, so that their endpoints go first). Sets still waiting are
    /// answered unsuccessful.
    pub fn shutdown(mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        self.sets.close();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for ParameterServer {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
    }
}

/// Keep ros2-client's store equal to ours: it publishes the event.
fn mirror(node: &Node, name: &str, value: ParameterValue) {
    // Declared there with the same names and types, so this cannot be
    // refused; if it were, only the event would be missing.
    let _ = node.set_parameter(name, value);
}

/// One `set_parameters` or `set_parameters_atomically` call, for the owner.
pub struct SetRequest {
    /// (index in the call, name, value) of the sets that passed the
    /// descriptors' checks.
    items: Vec<(usize, String, ParameterValue)>,
    /// Per index of the call: the descriptors' refusal, if any.
    results: Vec<Option<Result<(), String>>>,
    atomic: bool,
    store: Arc<Mutex<Store>>,
    reply: oneshot::Sender<Vec<Result<(), String>>>,
}

impl SetRequest {
    /// The sets for the owner, in call order.
    pub fn items(&self) -> impl Iterator<Item = (&str, &ParameterValue)> {
        self.items.iter().map(|(_, n, v)| (n.as_str(), v))
    }

    /// All or nothing (`set_parameters_atomically`).
    pub fn atomic(&self) -> bool {
        self.atomic
    }

    /// Judge and apply the sets through `owner` and answer the peer; what
    /// was applied is stored and published on `/parameter_events`. Each set
    /// of `set_parameters` stands on its own (in call order, each seeing
    /// the ones before); an atomic call applies nothing unless the owner
    /// accepts every set.
    pub fn answer<O: ParameterOwner>(mut self, node: &Node, owner: &mut O) {
        let items = std::mem::take(&mut self.items);
        if self.atomic {
            let mut changes = Vec::with_capacity(items.len());
            let mut refusal = None;
            for (i, name, value) in &items {
                match owner.check(name, value) {
                    Ok(c) => changes.push((*i, name.clone(), value.clone(), c)),
                    Err(reason) => {
                        refusal = Some((*i, reason));
                        break;
                    }
                }
            }
            if let Some((_, reason)) = refusal {
                // Nothing applied: every set of the call reports the refusal.
                for r in self.results.iter_mut() {
                    *r = Some(Err(reason.clone()));
                }
            } else {
                for (i, name, value, c) in changes {
                    let r = owner.apply(&name, c);
                    if r.is_ok() {
                        self.store_value(node, &name, value);
                    }
                    self.results[i] = Some(r);
                }
            }
        } else {
            for (i, name, value) in items {
                let r = owner
                    .check(&name, &value)
                    .and_then(|c| owner.apply(&name, c));
                if r.is_ok() {
                    self.store_value(node, &name, value);
                }
                self.results[i] = Some(r);
            }
        }
        let results = self
            .results
            .into_iter()
            .map(|r| r.unwrap_or_else(|| Err("not judged".to_string())))
            .collect();
        // The peer may have given up; nothing to do then.
        let _ = self.reply.send(results);
    }

    fn store_value(&self, node: &Node, name: &str, value: ParameterValue) {
        if let Some(e) = lock(&self.store).entries.get_mut(name) {
            e.value = value.clone();
        }
        mirror(node, name, value);
    }
}

type Srv<Req, Resp> = Server<Req, Resp>;

/// The six services' endpoints.
struct Servers {
    list: Srv<ListParametersRequest, ListParametersResponse>,
    get: Srv<GetParametersRequest, GetParametersResponse>,
    types: Srv<GetParameterTypesRequest, GetParameterTypesResponse>,
    describe: Srv<DescribeParametersRequest, DescribeParametersResponse>,
    set: Srv<SetParametersRequest, SetParametersResponse>,
    set_atomically: Srv<SetParametersRequest, SetParametersAtomicallyResponse>,
}

fn server<Req, Resp>(
    node: &mut Node,
    base: &str,
    service: &str,
    ty: &str,
) -> Result<Srv<Req, Resp>, ParameterError>
where
    Req: ros2_client::Message + Clone + 'static,
    Resp: ros2_client::Message + 'static,
{
    let name = Name::new(base, service).map_err(|e| ParameterError::Name {
        node: base.to_string(),
        reason: e.to_string(),
    })?;
    node.create_server(
        ServiceMapping::Enhanced,
        &name,
        &ServiceTypeName::new("rcl_interfaces", ty),
        qos::services(),
        qos::services(),
    )
    .map_err(|source| ParameterError::Service {
        service: format!("{base}/{service}"),
        source,
    })
}

impl Servers {
    fn create(node: &mut Node) -> Result<Self, ParameterError> {
        let base = node.fully_qualified_name();
        Ok(Self {
            list: server(node, &base, "list_parameters", "ListParameters")?,
            get: server(node, &base, "get_parameters", "GetParameters")?,
            types: server(node, &base, "get_parameter_types", "GetParameterTypes")?,
            describe: server(node, &base, "describe_parameters", "DescribeParameters")?,
            set: server(node, &base, "set_parameters", "SetParameters")?,
            set_atomically: server(
                node,
                &base,
                "set_parameters_atomically",
                "SetParametersAtomically",
            )?,
        })
    }

    /// Serve until `stop`. Every request read is answered: reads at once,
    /// sets when the owner has judged them (many may wait at a time).
    ///
    /// The readers are polled every [`POLL`] with a plain take. Replies go
    /// out on the service's one reply topic, which every client of the
    /// service reads; a client keeps the last 10 replies by default (the
    /// ROS service QoS), so one with more calls in flight than that before
    /// it spins loses replies whatever the server does (measured: 100 of
    /// 100 requests read and answered here, half lost at clients of depth
    /// 10, none at depth 100).
    async fn run(
        self,
        store: Arc<Mutex<Store>>,
        sets: mpsc::Sender<SetRequest>,
        mut stop: oneshot::Receiver<()>,
    ) {
        let mut pending = FuturesUnordered::new();
        let mut judged = std::collections::VecDeque::new();
        let mut pacer = ReplyPacer::new();
        loop {
            self.serve_reads(&store);
            for (id, req) in take(&self.set) {
                pending.push(forward(&store, &sets, id, req, false));
            }
            for (id, req) in take(&self.set_atomically) {
                pending.push(forward(&store, &sets, id, req, true));
            }
            // Replies are paced, not sent in one burst (see REPLY_SPACING);
            // what was set stands meanwhile.
            pacer.refill();
            while !judged.is_empty() && pacer.take() {
                if let Some((atomic, id, results)) = judged.pop_front() {
                    self.answer_set(atomic, id, results);
                }
            }
            tokio::select! {
                _ = &mut stop => break,
                Some(done) = pending.next() => judged.push_back(done),
                _ = tokio::time::sleep(POLL) => {}
            }
        }
    }

    /// Answer every reading request waiting now.
    fn serve_reads(&self, store: &Mutex<Store>) {
        // A reply that cannot be sent is the peer's loss (its call times
        // out); there is nothing else to do with it.
        for (id, req) in take(&self.list) {
            let result = lock(store).list(&req.prefixes, req.depth);
            let _ = self
                .list
                .send_response(id, ListParametersResponse { result });
        }
        for (id, req) in take(&self.get) {
            let values = {
                let s = lock(store);
                req.names
                    .iter()
                    .map(|n| {
                        s.entries
                            .get(n)
                            .map_or(ParameterValue::NotSet, |e| e.value.clone())
                            .into()
                    })
                    .collect()
            };
            let _ = self.get.send_response(id, GetParametersResponse { values });
        }
        for (id, req) in take(&self.types) {
            let values = {
                let s = lock(store);
                req.names
                    .iter()
                    .map(|n| {
                        s.entries.get(n).map_or(raw::ParameterType::NOT_SET, |e| {
                            e.value.to_parameter_type() as u8
                        })
                    })
                    .collect()
            };
            let _ = self
                .types
                .send_response(id, GetParameterTypesResponse { values });
        }
        for (id, req) in take(&self.describe) {
            let values = {
                let s = lock(store);
                req.names.iter().map(|n| s.describe(n)).collect()
            };
            let _ = self
                .describe
                .send_response(id, DescribeParametersResponse { values });
        }
    }

    /// Reply to a set the owner has judged (what it did stands even if the
    /// reply is lost).
    fn answer_set(
        &self,
        atomic: bool,
        id: ros2_client::RmwRequestId,
        results: Vec<Result<(), String>>,
    ) {
        if atomic {
            let result = atomic_result(results).into();
            let _ = self
                .set_atomically
                .send_response(id, SetParametersAtomicallyResponse { result });
        } else {
            let results = results.into_iter().map(Into::into).collect();
            let _ = self
                .set
                .send_response(id, SetParametersResponse { results });
        }
    }
}

/// How often the services look for requests.
const POLL: std::time::Duration = std::time::Duration::from_millis(5);

/// Set replies sent at once before pacing starts.
const REPLY_BURST: f64 = 8.0;
/// Then one set reply per this much time. Every reply reaches every client
/// of the service (one reply topic), and a client holds only its reply
/// QoS depth (10 by default) of them until it takes them: a burst of judged
/// replies overflows it. Measured with 30 rclpy clients × 10 calls at once
/// (tests/ros/test_param_load.py): all replies at once, 14 of 300 answered;
/// this pacer, 300 of 300; an rclpy node (one call at a time) 78–185.
const REPLY_SPACING: std::time::Duration = std::time::Duration::from_millis(15);

/// A token bucket for set replies: [`REPLY_BURST`] at once, then one per
/// [`REPLY_SPACING`].
struct ReplyPacer {
    tokens: f64,
    last: std::time::Instant,
}

impl ReplyPacer {
    fn new() -> Self {
        Self {
            tokens: REPLY_BURST,
            last: std::time::Instant::now(),
        }
    }

    fn refill(&mut self) {
        let now = std::time::Instant::now();
        let earned = (now - self.last).as_secs_f64() / REPLY_SPACING.as_secs_f64();
        self.tokens = (self.tokens + earned).min(REPLY_BURST);
        self.last = now;
    }

    fn take(&mut self) -> bool {
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// Most requests taken from one service per poll.
const TAKE_PER_POLL: usize = 256;

/// The requests waiting at `server` (unreadable ones are skipped: without
/// a request id there is nobody to answer).
fn take<Req, Resp>(server: &Srv<Req, Resp>) -> Vec<(ros2_client::RmwRequestId, Req)>
where
    Req: ros2_client::Message + 'static,
    Resp: ros2_client::Message + 'static,
{
    let mut out = Vec::new();
    for _ in 0..TAKE_PER_POLL {
        match server.receive_request() {
            Ok(Some(r)) => out.push(r),
            Ok(None) => break,
            Err(_) => continue,
        }
    }
    out
}

/// The one result of an atomic call: the first refusal, if any.
fn atomic_result(results: Vec<Result<(), String>>) -> Result<(), String> {
    results.into_iter().find(|r| r.is_err()).unwrap_or(Ok(()))
}

/// Check a call against the descriptors and hand what passed to the owner;
/// resolves to (atomic, id, a result per parameter).
async fn forward(
    store: &Arc<Mutex<Store>>,
    sets: &mpsc::Sender<SetRequest>,
    id: ros2_client::RmwRequestId,
    req: SetParametersRequest,
    atomic: bool,
) -> (bool, ros2_client::RmwRequestId, Vec<Result<(), String>>) {
    let n = req.parameter.len();
    let mut results: Vec<Option<Result<(), String>>> = vec![None; n];
    let mut items = Vec::new();
    {
        let s = lock(store);
        for (i, p) in req.parameter.into_iter().enumerate() {
            let value = ParameterValue::from(p.value);
            match s.precheck(&p.name, &value) {
                Some(reason) => results[i] = Some(Err(reason)),
                None => items.push((i, p.name, value)),
            }
        }
    }
    let refused_here = results.iter().any(Option::is_some);
    if items.is_empty() || (atomic && refused_here) {
        let results = results
            .into_iter()
            .map(|r| r.unwrap_or(Ok(())))
            .collect::<Vec<_>>();
        // An atomic call with a refusal applies nothing: only the refusal
        // is reported.
        return (atomic, id, results);
    }
    let (tx, rx) = oneshot::channel();
    let request = SetRequest {
        items,
        results,
        atomic,
        store: Arc::clone(store),
        reply: tx,
    };
    let gone = vec![Err("the node is shutting down".to_string()); n];
    if sets.send(request).await.is_err() {
        return (atomic, id, gone);
    }
    match rx.await {
        Ok(results) => (atomic, id, results),
        Err(_) => (atomic, id, gone),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store() -> Store {
        let mut entries = BTreeMap::new();
        for (name, value, d) in [
            (
                "rate",
                ParameterValue::Double(1.0),
                Descriptor::new("pace").range(Range::floating(0.0, 1000.0)),
            ),
            (
                "count",
                ParameterValue::Integer(3),
                Descriptor::new("n").range(Range::Integer {
                    from: 0,
                    to: 10,
                    step: 2,
                }),
            ),
            (
                "gravity",
                ParameterValue::Double(9.8),
                Descriptor::new("g").read_only(),
            ),
            ("a.b.c", ParameterValue::Boolean(true), Descriptor::new("x")),
            ("a.b", ParameterValue::Boolean(true), Descriptor::new("x")),
        ] {
            entries.insert(
                name.to_string(),
                Entry {
                    value,
                    descriptor: d,
                },
            );
        }
        Store {
            entries,
            read_only_reason: Box::new(|n, _| format!("{n} is read-only")),
        }
    }

    #[test]
    fn descriptors_refuse_before_the_owner_sees_a_set() {
        let s = store();
        assert_eq!(s.precheck("rate", &ParameterValue::Double(5.0)), None);
        let e = s.precheck("rate", &ParameterValue::Double(-1.0)).unwrap();
        assert!(e.contains(">= 0") && e.contains("rate"), "{e}");
        let e = s
            .precheck("rate", &ParameterValue::Double(f64::NAN))
            .unwrap();
        assert!(e.contains("finite"), "{e}");
        let e = s.precheck("rate", &ParameterValue::Integer(5)).unwrap();
        assert!(e.contains("double") && e.contains("integer"), "{e}");
        assert_eq!(
            s.precheck("gravity", &ParameterValue::Double(1.0)).unwrap(),
            "gravity is read-only"
        );
        assert!(s
            .precheck("nothing", &ParameterValue::Double(1.0))
            .unwrap()
            .contains("not declared"));
        assert!(s.precheck("count", &ParameterValue::Integer(4)).is_none());
        assert!(s
            .precheck("count", &ParameterValue::Integer(5))
            .unwrap()
            .contains("steps"));
        assert!(s.precheck("count", &ParameterValue::Integer(12)).is_some());
        assert!(s.precheck("rate", &ParameterValue::NotSet).is_some());
    }

    #[test]
    fn describe_carries_the_descriptor() {
        let s = store();
        let d = s.describe("rate");
        assert_eq!(d.r#type, raw::ParameterType::DOUBLE);
        assert_eq!(d.description, "pace");
        assert!(!d.read_only);
        assert_eq!(d.floating_point_range.len(), 1);
        assert_eq!(d.floating_point_range[0].to_value, 1000.0);
        assert!(s.describe("gravity").read_only);
        assert_eq!(s.describe("count").integer_range[0].step, 2);
        assert_eq!(s.describe("nothing").r#type, raw::ParameterType::NOT_SET);
    }

    #[test]
    fn list_follows_rclcpp() {
        let s = store();
        let all = s.list(&[], 0);
        assert_eq!(all.names, ["a.b", "a.b.c", "count", "gravity", "rate"]);
        assert_eq!(all.prefixes, ["a", "a.b"]);
        assert_eq!(s.list(&[], 1).names, ["count", "gravity", "rate"]);
        // The separator after the prefix counts toward the depth.
        assert!(s.list(&["a".into()], 1).names.is_empty());
        assert_eq!(s.list(&["a".into()], 2).names, ["a.b"]);
        assert_eq!(s.list(&["a".into()], 0).names, ["a.b", "a.b.c"]);
    }

    #[test]
    fn an_atomic_call_reports_its_first_refusal() {
        assert_eq!(atomic_result(vec![Ok(()), Ok(())]), Ok(()));
        assert_eq!(
            atomic_result(vec![Ok(()), Err("b".into()), Err("c".into())]),
            Err("b".into())
        );
    }
}
