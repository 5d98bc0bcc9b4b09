//! The owner's side of the services: the sets to judge and answer, and its
//! own updates of the values it shows.

use std::sync::mpsc::{sync_channel, Receiver};
use std::sync::{Arc, Mutex};

use ros2_client::{Node, ParameterValue};
use tokio::sync::{mpsc, oneshot};

use super::store::{lock, same_type, type_name, Store};
use super::{ParameterError, ParameterOwner};

/// Changes waiting for one [`RemoteParameters::watch`]er.
pub const WATCH_QUEUE: usize = 256;

/// Sets waiting for the owner; beyond this the service task waits (it
/// keeps reading, so nothing is lost, only delayed).
pub(super) const SET_QUEUE: usize = 64;

/// The running parameter services of a node, and its side of the sets.
pub struct ParameterServer {
    pub(super) store: Arc<Mutex<Store>>,
    pub(super) sets: mpsc::Receiver<SetRequest>,
    /// The queue's entry, for [`RemoteParameters`].
    pub(super) sets_in: mpsc::Sender<SetRequest>,
    pub(super) stop: Option<oneshot::Sender<()>>,
    pub(super) thread: Option<std::thread::JoinHandle<()>>,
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

    /// A handle that reads and sets these parameters from elsewhere (another
    /// protocol than the ROS services): its sets go through the same checks
    /// and the same owner as the services' sets.
    pub fn remote(&self) -> RemoteParameters {
        RemoteParameters {
            store: Arc::clone(&self.store),
            sets: self.sets_in.clone(),
        }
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
            s.changed(name, &value);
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

/// The parameters of a [`ParameterServer`] for another front end than the
/// ROS services: reads from the store, sets through the descriptors' checks
/// and then the owner ([`ParameterServer::next_set`]), like a
/// `set_parameters` call.
#[derive(Clone)]
pub struct RemoteParameters {
    store: Arc<Mutex<Store>>,
    sets: mpsc::Sender<SetRequest>,
}

impl RemoteParameters {
    /// The values of `names` that are declared (every parameter, in name
    /// order, when `names` is empty).
    pub fn get(&self, names: &[String]) -> Vec<(String, ParameterValue)> {
        let s = lock(&self.store);
        if names.is_empty() {
            return s
                .entries
                .iter()
                .map(|(n, e)| (n.clone(), e.value.clone()))
                .collect();
        }
        names
            .iter()
            .filter_map(|n| s.entries.get(n).map(|e| (n.clone(), e.value.clone())))
            .collect()
    }

    /// The declared type of `name` (its value's), if declared.
    pub fn value_of(&self, name: &str) -> Option<ParameterValue> {
        lock(&self.store).entries.get(name).map(|e| e.value.clone())
    }

    /// Every change of a value from now on, by a set or by the owner's
    /// [update](ParameterServer::update), as (name, new value); at most
    /// [`WATCH_QUEUE`] waiting (further changes are missed until it is read).
    pub fn watch(&self) -> Receiver<(String, ParameterValue)> {
        let (tx, rx) = sync_channel(WATCH_QUEUE);
        lock(&self.store).watchers.push(tx);
        rx
    }

    /// Set `items` as one `set_parameters` call (each on its own, in
    /// order); a result per item, once the owner has judged them.
    pub async fn set(&self, items: Vec<(String, ParameterValue)>) -> Vec<Result<(), String>> {
        submit_sets(&self.store, &self.sets, items, false).await
    }
}

/// Check `items` against the descriptors and hand what passed to the owner;
/// a result per item, in order (an atomic call with a refusal applies
/// nothing and reports only the refusal).
pub(super) async fn submit_sets(
    store: &Arc<Mutex<Store>>,
    sets: &mpsc::Sender<SetRequest>,
    items: Vec<(String, ParameterValue)>,
    atomic: bool,
) -> Vec<Result<(), String>> {
    let n = items.len();
    let mut results: Vec<Option<Result<(), String>>> = vec![None; n];
    let mut passed = Vec::new();
    {
        let s = lock(store);
        for (i, (name, value)) in items.into_iter().enumerate() {
            match s.precheck(&name, &value) {
                Some(reason) => results[i] = Some(Err(reason)),
                None => passed.push((i, name, value)),
            }
        }
    }
    let refused_here = results.iter().any(Option::is_some);
    if passed.is_empty() || (atomic && refused_here) {
        return results.into_iter().map(|r| r.unwrap_or(Ok(()))).collect();
    }
    let (tx, rx) = oneshot::channel();
    let request = SetRequest {
        items: passed,
        results,
        atomic,
        store: Arc::clone(store),
        reply: tx,
    };
    let gone = vec![Err("the node is shutting down".to_string()); n];
    if sets.send(request).await.is_err() {
        return gone;
    }
    rx.await.unwrap_or(gone)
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
    pub(super) items: Vec<(usize, String, ParameterValue)>,
    /// Per index of the call: the descriptors' refusal, if any.
    pub(super) results: Vec<Option<Result<(), String>>>,
    pub(super) atomic: bool,
    pub(super) store: Arc<Mutex<Store>>,
    pub(super) reply: oneshot::Sender<Vec<Result<(), String>>>,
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
        {
            let mut s = lock(&self.store);
            if let Some(e) = s.entries.get_mut(name) {
                e.value = value.clone();
                s.changed(name, &value);
            }
        }
        mirror(node, name, value);
    }
}
