//! # A Foxglove endpoint beside the DDS one
//!
//! A WebSocket server speaking the Foxglove protocol (`foxglove.sdk.v1`, the
//! `foxglove` crate's server) that shows a node's topics to the Foxglove app
//! or a browser page, with no ROS install on the viewer's side:
//!
//! - every published topic is a channel with its `ros2msg` schema (as a bag
//!   stores it, [`crate::bag::schema_of`]) and message encoding `cdr`; what
//!   goes out is the ROS 2 CDR the node puts on DDS ([`crate::bag::cdr`],
//!   the serializer ros2-client uses, encapsulation header included);
//! - clients may publish on the topics the owner accepts (its command
//!   topics): their messages wait, bounded, for the owner's next
//!   [`Bridge::take_client_messages`], which hands them to the same inboxes
//!   as a DDS peer's ([`crate::inbox::ForeignInbox::push_cdr`]);
//! - parameters are read and set through the protocol's parameter
//!   capability, backed by the node's own store and owner
//!   ([`crate::parameters::RemoteParameters`]: the same checks as a
//!   `set_parameters` call).
//!
//! A slow or vanished client never slows the caller: [`Tap::publish`]
//! serializes only for a channel some client subscribed to and hands the
//! bytes to a queue of [`OUTBOX`] messages, emptied by a thread of its own
//! into the server; when that queue is full the message is dropped and
//! counted ([`BridgeStats::dropped`]). Each client then has the server's
//! outbox of [`CLIENT_BACKLOG`] messages, from which the server drops the
//! oldest when the client does not read (the `foxglove` crate 0.30 does
//! not count those drops).

mod parameters;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::Arc;

use ::foxglove::websocket::{Capability, Client, ClientChannel, ServerListener};
use ::foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use serde::Serialize;

use crate::parameters::RemoteParameters;

/// The address a Foxglove endpoint binds by default (this machine only).
pub const DEFAULT_ADDRESS: &str = "127.0.0.1";
/// The port a Foxglove endpoint binds by default (foxglove_bridge's).
pub const DEFAULT_PORT: u16 = 8765;
/// Messages waiting between the caller and the server's thread.
pub const OUTBOX: usize = 256;
/// Messages the server queues per client before it drops the oldest.
pub const CLIENT_BACKLOG: usize = 64;
/// Client messages waiting for the owner.
pub const CLIENT_INBOX: usize = 256;
/// Largest client message accepted, bytes (a command is a few dozen).
pub const MAX_CLIENT_MESSAGE: usize = 64 * 1024;
/// The message encoding of every channel.
pub const ENCODING: &str = "cdr";
/// The schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "ros2msg";

/// Where the endpoint listens.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BridgeConfig {
    /// Address to bind (an IP address or a host name).
    pub address: String,
    /// Port (0: any free port).
    pub port: u16,
}

impl Default for BridgeConfig {
    fn default() -> Self {
        Self {
            address: DEFAULT_ADDRESS.to_string(),
            port: DEFAULT_PORT,
        }
    }
}

/// One topic of the endpoint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelSpec {
    /// Fully qualified topic name.
    pub topic: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// Its `ros2msg` schema.
    pub schema: String,
}

/// What can stop the endpoint from starting.
#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    /// The server could not bind or start.
    #[error("Foxglove endpoint on {address}:{port}: {reason}")]
    Start {
        /// Address asked for.
        address: String,
        /// Port asked for.
        port: u16,
        /// Why.
        reason: String,
    },
    /// A channel could not be created.
    #[error("Foxglove channel {topic}: {reason}")]
    Channel {
        /// Its topic.
        topic: String,
        /// Why.
        reason: String,
    },
    /// The thread that feeds the server could not start.
    #[error("Foxglove endpoint thread: {0}")]
    Thread(std::io::Error),
}

/// A message a client published, for the owner.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClientMessage {
    /// The topic (one the owner accepts).
    pub topic: String,
    /// Who sent it (`foxglove client N`), for log lines.
    pub source: String,
    /// Its ROS 2 CDR, or why it cannot be read (an encoding other than
    /// CDR, too large).
    pub payload: Result<Vec<u8>, String>,
}

/// The endpoint's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BridgeStats {
    /// Clients connected now.
    pub clients: usize,
    /// Messages handed to the server.
    pub sent: u64,
    /// Messages dropped because [`OUTBOX`] was full.
    pub dropped: u64,
    /// Messages that could not be serialized.
    pub encode_failures: u64,
    /// Client messages handed to the owner.
    pub client_messages: u64,
    /// Client messages refused here (a topic that takes none, the owner's
    /// queue full).
    pub client_refused: u64,
}

#[derive(Default)]
struct Counters {
    sent: AtomicU64,
    dropped: AtomicU64,
    encode_failures: AtomicU64,
    client_messages: AtomicU64,
    client_refused: AtomicU64,
}

/// One message on its way to the server: (channel index, CDR).
type Outgoing = (usize, Vec<u8>);

/// The caller's side of the published channels: cheap to clone, never
/// blocks.
#[derive(Clone)]
pub struct Tap {
    channels: Arc<Vec<Arc<RawChannel>>>,
    outbox: SyncSender<Outgoing>,
    counters: Arc<Counters>,
}

impl Tap {
    /// Whether some client subscribed to channel `index` (else publishing
    /// costs nothing).
    pub fn wants(&self, index: usize) -> bool {
        self.channels.get(index).is_some_and(|c| c.has_sinks())
    }

    /// Publish `msg` on channel `index` as ROS 2 CDR, if a client wants it.
    pub fn publish<T: Serialize>(&self, index: usize, msg: &T) {
        if !self.wants(index) {
            return;
        }
        match crate::bag::cdr(msg) {
            Ok(bytes) => self.publish_cdr(index, bytes),
            Err(_) => {
                self.counters
                    .encode_failures
                    .fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// Publish a ready CDR payload (little endian, without the
    /// encapsulation header, as [`crate::serialized`] sends it) on channel
    /// `index`, if a client wants it.
    pub fn publish_payload(&self, index: usize, payload: &[u8]) {
        if !self.wants(index) {
            return;
        }
        let header = crate::serialized::CDR_LE_HEADER;
        let mut cdr = Vec::with_capacity(header.len() + payload.len());
        cdr.extend_from_slice(&header);
        cdr.extend_from_slice(payload);
        self.publish_cdr(index, cdr);
    }

    /// Publish ready CDR (encapsulation header included) on channel
    /// `index`, if a client wants it.
    pub fn publish_cdr(&self, index: usize, cdr: Vec<u8>) {
        if !self.wants(index) {
            return;
        }
        match self.outbox.try_send((index, cdr)) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.counters.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// A running Foxglove endpoint.
pub struct Bridge {
    /// The channels' context (the server holds it weakly only).
    _context: Arc<Context>,
    handle: Option<::foxglove::WebSocketServerHandle>,
    topics: Vec<String>,
    tap: Tap,
    inbox: Receiver<ClientMessage>,
    /// The parameter store's changes, for the clients subscribed to them.
    parameter_changes: Option<Receiver<(String, ros2_client::ParameterValue)>>,
    counters: Arc<Counters>,
    feeder: Option<std::thread::JoinHandle<()>>,
    port: u16,
}

impl Bridge {
    /// Start serving `published` (channels, in this order: a channel's
    /// index is its place here) on `config`, taking client messages on the
    /// topics of `accepted` and, with `parameters`, the parameter
    /// capability. `name` is the server's name clients show.
    pub async fn start(
        config: &BridgeConfig,
        name: &str,
        published: &[ChannelSpec],
        accepted: &[ChannelSpec],
        parameters: Option<RemoteParameters>,
    ) -> Result<Bridge, BridgeError> {
        let context = Context::new();
        let mut channels = Vec::with_capacity(published.len());
        for spec in published {
            let schema = Schema::new(
                spec.type_name.clone(),
                SCHEMA_ENCODING,
                spec.schema.clone().into_bytes(),
            );
            let channel = ChannelBuilder::new(&spec.topic)
                .context(&context)
                .message_encoding(ENCODING)
                .schema(schema)
                .build_raw()
                .map_err(|e| BridgeError::Channel {
                    topic: spec.topic.clone(),
                    reason: e.to_string(),
                })?;
            channels.push(channel);
        }
        let counters = Arc::new(Counters::default());
        let (inbox_tx, inbox) = mpsc::sync_channel(CLIENT_INBOX);
        let listener = Listener {
            accepted: accepted.iter().map(|c| c.topic.clone()).collect(),
            inbox: inbox_tx,
            counters: Arc::clone(&counters),
        };
        let mut capabilities = vec![Capability::ClientPublish];
        let mut server = WebSocketServer::new()
            .name(name)
            .bind(&config.address, config.port)
            .context(&context)
            .message_backlog_size(CLIENT_BACKLOG)
            .supported_encodings([ENCODING])
            .listener(Arc::new(listener));
        let fail = |reason: String| BridgeError::Start {
            address: config.address.clone(),
            port: config.port,
            reason,
        };
        let parameter_changes = parameters.as_ref().map(|remote| remote.watch());
        if let Some(remote) = parameters {
            // Sets are answered by tasks on the caller's runtime.
            let runtime = tokio::runtime::Handle::try_current()
                .map_err(|e| fail(format!("needs a tokio runtime: {e}")))?;
            capabilities.push(Capability::Parameters);
            server = server.parameter_handler(Arc::new(parameters::Handler::new(remote, runtime)));
        }
        let handle = server
            .capabilities(capabilities)
            .start()
            .await
            .map_err(|e| fail(e.to_string()))?;
        let port = handle.port();
        let channels = Arc::new(channels);
        let (outbox, outgoing) = mpsc::sync_channel::<Outgoing>(OUTBOX);
        let feeder = {
            let channels = Arc::clone(&channels);
            let counters = Arc::clone(&counters);
            std::thread::Builder::new()
                .name("foxglove-feeder".into())
                .spawn(move || {
                    // Ends when every Tap is gone.
                    for (index, bytes) in outgoing {
                        if let Some(c) = channels.get(index) {
                            c.log_with_meta(&bytes, PartialMetadata::default());
                            counters.sent.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                })
                .map_err(BridgeError::Thread)?
        };
        Ok(Bridge {
            _context: context,
            handle: Some(handle),
            topics: published.iter().map(|c| c.topic.clone()).collect(),
            tap: Tap {
                channels,
                outbox,
                counters: Arc::clone(&counters),
            },
            inbox,
            parameter_changes,
            counters,
            feeder: Some(feeder),
            port,
        })
    }

    /// The port it listens on (the one asked for, or the free one found
    /// for port 0).
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The index of the channel of `topic`, if published.
    pub fn channel(&self, topic: &str) -> Option<usize> {
        self.topics.iter().position(|t| t == topic)
    }

    /// The publishing side (clone it where messages are made).
    pub fn tap(&self) -> Tap {
        self.tap.clone()
    }

    /// Every client message waiting, in arrival order.
    pub fn take_client_messages(&self) -> Vec<ClientMessage> {
        self.inbox.try_iter().take(CLIENT_INBOX).collect()
    }

    /// Send the parameter changes made since the last call (by any front
    /// end, or by the node itself) to the clients subscribed to them; the
    /// server filters by subscription.
    pub fn push_parameter_changes(&self) {
        let (Some(changes), Some(handle)) = (&self.parameter_changes, &self.handle) else {
            return;
        };
        let changed: Vec<_> = changes
            .try_iter()
            .take(crate::parameters::WATCH_QUEUE)
            .map(|(name, value)| parameters::to_protocol(name, value))
            .collect();
        if !changed.is_empty() {
            handle.publish_parameter_values(changed);
        }
    }

    /// The counters now.
    pub fn stats(&self) -> BridgeStats {
        let c = &self.counters;
        BridgeStats {
            clients: self.handle.as_ref().map_or(0, |h| h.client_count()),
            sent: c.sent.load(Ordering::Relaxed),
            dropped: c.dropped.load(Ordering::Relaxed),
            encode_failures: c.encode_failures.load(Ordering::Relaxed),
            client_messages: c.client_messages.load(Ordering::Relaxed),
            client_refused: c.client_refused.load(Ordering::Relaxed),
        }
    }

    /// Close the connections and stop the server.
    pub async fn stop(mut self) {
        if let Some(h) = self.handle.take().map(|h| h.stop()) {
            h.wait().await;
        }
        // The feeder ends once the last Tap (this one and the caller's
        // clones) is dropped; it is not waited for.
        drop(self.feeder.take());
    }
}

/// The server's callbacks: client messages to the owner's queue.
struct Listener {
    accepted: Vec<String>,
    inbox: SyncSender<ClientMessage>,
    counters: Arc<Counters>,
}

impl ServerListener for Listener {
    fn on_message_data(&self, client: Client, channel: &ClientChannel, payload: &[u8]) {
        let refuse = |why: String| {
            self.counters.client_refused.fetch_add(1, Ordering::Relaxed);
            client.send_status(::foxglove::websocket::Status::warning(why));
        };
        if !self.accepted.contains(&channel.topic) {
            refuse(format!(
                "{}: takes no client messages (accepted: {})",
                channel.topic,
                self.accepted.join(", ")
            ));
            return;
        }
        let payload = if channel.encoding != ENCODING {
            Err(format!(
                "encoding {:?} refused: messages are ROS 2 CDR ({ENCODING:?})",
                channel.encoding
            ))
        } else if payload.len() > MAX_CLIENT_MESSAGE {
            Err(format!(
                "{} bytes refused: at most {MAX_CLIENT_MESSAGE}",
                payload.len()
            ))
        } else {
            Ok(payload.to_vec())
        };
        let message = ClientMessage {
            topic: channel.topic.clone(),
            source: format!("foxglove client {}", client.id()),
            payload,
        };
        match self.inbox.try_send(message) {
            Ok(()) => {
                self.counters
                    .client_messages
                    .fetch_add(1, Ordering::Relaxed);
            }
            Err(_) => refuse(format!(
                "{}: the node's queue of {CLIENT_INBOX} client messages is full",
                channel.topic
            )),
        }
    }
}

/// `rcl_interfaces/msg/Log`, for a `/rosout` channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogRecord {
    /// Wall time: (s, ns).
    pub stamp: (i32, u32),
    /// 10 debug, 20 info, 30 warn, 40 error, 50 fatal.
    pub level: u8,
    /// Logger name.
    pub name: String,
    /// The line.
    pub msg: String,
    /// Source file.
    pub file: String,
    /// Function (empty: Rust has none at run time).
    pub function: String,
    /// Source line.
    pub line: u32,
}

#[cfg(test)]
mod tests;
