//! The six `rcl_interfaces` parameter services, on a thread of their own:
//! reads answered from the store at once, sets checked against the
//! descriptors and handed to the owner.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use futures::stream::{FuturesUnordered, StreamExt};
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, SetParametersAtomicallyResponse, SetParametersRequest,
    SetParametersResponse,
};
use ros2_client::{
    Name, Node, ParameterValue, ReadResult, RmwRequestId, Server, ServiceMapping, ServiceTypeName,
};
use tokio::sync::{mpsc, oneshot};

use super::replies::{Replies, MAX_WAITING};
use super::server::{submit_sets, SetRequest};
use super::store::{lock, Store};
use super::ParameterError;
use crate::logging::LogLimit;
use crate::qos;

type Srv<Req, Resp> = Server<Req, Resp>;

/// The six services' endpoints.
pub(super) struct Servers {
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
    pub(super) fn create(node: &mut Node) -> Result<Self, ParameterError> {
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
    /// The loop sleeps until a request arrives at any of the services (the
    /// readers' wakers), a set is judged, or, while replies wait for their
    /// pace, the next [`POLL`]; then it takes every request waiting. Idle,
    /// it wakes once per [`IDLE_POLL`] only (polling every [`POLL`] cost a
    /// node 0.75 % of a core doing nothing). Replies go
    /// out on the service's one reply topic, which every client of the
    /// service reads; a client keeps the last 10 replies by default (the
    /// ROS service QoS), so one with more calls in flight than that before
    /// it spins loses replies whatever the server does (measured: 100 of
    /// 100 requests read and answered here, half lost at clients of depth
    /// 10, none at depth 100).
    pub(super) async fn run(
        self,
        store: Arc<Mutex<Store>>,
        sets: mpsc::Sender<SetRequest>,
        mut stop: oneshot::Receiver<()>,
    ) {
        let mut pending = FuturesUnordered::new();
        let mut replies = Replies::new(Instant::now());
        let mut unsent = LogLimit::new(Duration::from_secs(1));
        loop {
            self.serve_reads(&store);
            // Sets in flight are bounded: beyond the bound, requests wait
            // in the service's reader (keep last qos::SERVICE_DEPTH).
            if pending.len() + replies.len() < MAX_WAITING {
                for (id, req) in take(&self.set) {
                    pending.push(forward(&store, &sets, id, req, false));
                }
                for (id, req) in take(&self.set_atomically) {
                    pending.push(forward(&store, &sets, id, req, true));
                }
            }
            // Replies are paced within a deadline (see `replies`); what was
            // set stands meanwhile.
            for (atomic, id, results) in replies.due(Instant::now()) {
                if let Err(e) = self.answer_set(atomic, id, results) {
                    // The services have no logger of the node's: stderr,
                    // at most one line per second with a count.
                    if let Some(held) = unsent.admit() {
                        crate::console::eprint_line(format_args!(
                            "[WARN] [parameter services]: a set reply could not be sent: {e} \
                             ({held} more since the last line)"
                        ));
                    }
                }
            }
            // Replies waiting for their pace need the clock; else only an
            // arrival or a judged set has anything to do.
            let wait = if replies.len() > 0 { POLL } else { IDLE_POLL };
            let room = pending.len() + replies.len() < MAX_WAITING;
            tokio::select! {
                _ = &mut stop => break,
                Some(done) = pending.next() => replies.push(Instant::now(), done),
                arrived = self.next_arrival(room) => match arrived {
                    Arrival::Read(request) => self.answer_read(&store, request),
                    Arrival::Set(id, req, atomic) => {
                        pending.push(forward(&store, &sets, id, req, atomic));
                    }
                    Arrival::Unreadable => {}
                },
                _ = tokio::time::sleep(wait) => {}
            }
        }
    }

    /// The first request to arrive at any service, taken (sets only if
    /// `sets_too`: beyond the bound they wait in their reader).
    async fn next_arrival(&self, sets_too: bool) -> Arrival {
        let read = |r: ReadResult<(RmwRequestId, ReadRequest)>| {
            r.map_or(Arrival::Unreadable, |(id, q)| Arrival::Read((id, q)))
        };
        let set = |r: ReadResult<(RmwRequestId, SetParametersRequest)>, atomic| {
            r.map_or(Arrival::Unreadable, |(id, q)| Arrival::Set(id, q, atomic))
        };
        tokio::select! {
            r = self.list.async_receive_request() => read(r.map(|(i, q)| (i, ReadRequest::List(q)))),
            r = self.get.async_receive_request() => read(r.map(|(i, q)| (i, ReadRequest::Get(q)))),
            r = self.types.async_receive_request() => {
                read(r.map(|(i, q)| (i, ReadRequest::Types(q))))
            }
            r = self.describe.async_receive_request() => {
                read(r.map(|(i, q)| (i, ReadRequest::Describe(q))))
            }
            r = self.set.async_receive_request(), if sets_too => set(r, false),
            r = self.set_atomically.async_receive_request(), if sets_too => set(r, true),
        }
    }

    /// Answer every reading request waiting now.
    fn serve_reads(&self, store: &Mutex<Store>) {
        for (id, q) in take(&self.list) {
            self.answer_read(store, (id, ReadRequest::List(q)));
        }
        for (id, q) in take(&self.get) {
            self.answer_read(store, (id, ReadRequest::Get(q)));
        }
        for (id, q) in take(&self.types) {
            self.answer_read(store, (id, ReadRequest::Types(q)));
        }
        for (id, q) in take(&self.describe) {
            self.answer_read(store, (id, ReadRequest::Describe(q)));
        }
    }

    /// Answer one reading request from the store (the lock is released
    /// before the reply is written).
    fn answer_read(&self, store: &Mutex<Store>, (id, request): (RmwRequestId, ReadRequest)) {
        // A reply that cannot be sent is the peer's loss (its call times
        // out); there is nothing else to do with it.
        let _ = match request {
            ReadRequest::List(req) => {
                let result = lock(store).list(&req.prefixes, req.depth);
                self.list
                    .send_response(id, ListParametersResponse { result })
            }
            ReadRequest::Get(req) => {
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
                self.get.send_response(id, GetParametersResponse { values })
            }
            ReadRequest::Types(req) => {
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
                self.types
                    .send_response(id, GetParameterTypesResponse { values })
            }
            ReadRequest::Describe(req) => {
                let values = {
                    let s = lock(store);
                    req.names.iter().map(|n| s.describe(n)).collect()
                };
                self.describe
                    .send_response(id, DescribeParametersResponse { values })
            }
        };
    }

    /// Reply to a set the owner has judged (what it did stands even if the
    /// reply is lost); why the reply could not be sent.
    fn answer_set(
        &self,
        atomic: bool,
        id: ros2_client::RmwRequestId,
        results: Vec<Result<(), String>>,
    ) -> Result<(), String> {
        if atomic {
            let result = atomic_result(results).into();
            self.set_atomically
                .send_response(id, SetParametersAtomicallyResponse { result })
                .map_err(|e| format!("{e:?}"))
        } else {
            let results = results.into_iter().map(Into::into).collect();
            self.set
                .send_response(id, SetParametersResponse { results })
                .map_err(|e| format!("{e:?}"))
        }
    }
}

/// How often the services look again while set replies wait for their pace.
const POLL: Duration = Duration::from_millis(5);

/// How often they look with nothing to do (a request wakes them at once;
/// this only bounds the wait if a wake-up were ever lost).
const IDLE_POLL: Duration = Duration::from_millis(500);

/// A request of one of the four reading services.
enum ReadRequest {
    List(ListParametersRequest),
    Get(GetParametersRequest),
    Types(GetParameterTypesRequest),
    Describe(DescribeParametersRequest),
}

/// What woke the services.
enum Arrival {
    Read((RmwRequestId, ReadRequest)),
    /// A set (or, `true`, an atomic set) to check and forward.
    Set(RmwRequestId, SetParametersRequest, bool),
    /// A request that could not be read: nobody to answer.
    Unreadable,
}

/// Most requests taken from one service per poll.
const TAKE_PER_POLL: usize = 256;

/// The requests waiting at `server` (unreadable ones are skipped: without
/// a request id there is nobody to answer).
fn take<Req, Resp>(server: &Srv<Req, Resp>) -> Vec<(RmwRequestId, Req)>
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
    let items = req
        .parameter
        .into_iter()
        .map(|p| (p.name, ParameterValue::from(p.value)))
        .collect();
    (atomic, id, submit_sets(store, sets, items, atomic).await)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atomic_call_reports_its_first_refusal() {
        assert_eq!(atomic_result(vec![Ok(()), Ok(())]), Ok(()));
        assert_eq!(
            atomic_result(vec![Ok(()), Err("b".into()), Err("c".into())]),
            Err("b".into())
        );
    }
}
