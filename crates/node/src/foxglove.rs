//! The node's Foxglove endpoint (`ros2_glue::foxglove`): every topic of the
//! topic table the node publishes, `/rosout`, client publishing on its
//! command topics (advertised too, for their schemas), its parameters;
//! settings `foxglove.enabled`, `foxglove.address`, `foxglove.port`.
//!
//! The channels come from [`Topic::ALL`] (a new row is a new channel), with
//! the schema a bag stores ([`bag::schema_of`]) and the CDR the DDS
//! publisher sends. A client's message goes into the command topic's inbox
//! (`Inbox::push_cdr`) and meets the same judgement as a DDS peer's.

use ros2_client::ParameterValue;
use ros2_glue::bag;
use ros2_glue::foxglove::{Bridge, BridgeConfig, BridgeStats, ChannelSpec, Tap};
use ros2_glue::logging::Logger;
use ros2_glue::parameters::ParameterServer;
use ros2_glue::params_file::Assignment;
use ros2_glue::ros_args::RosArgs;
use rotor_session::interface::{MessageType, Topic, TopicRole};
use serde::Serialize;

use crate::msgs::{DiagnosticStatus, KeyValue};
use crate::params::ParamError;
use crate::run::Identity;
use crate::topics::Inboxes;

/// Switch the endpoint on or off.
pub const ENABLED: &str = "foxglove.enabled";
/// Address to bind.
pub const ADDRESS: &str = "foxglove.address";
/// Port to bind.
pub const PORT: &str = "foxglove.port";
/// The endpoint's parameters (not paths of the rig file).
pub const NAMES: [&str; 3] = [ENABLED, ADDRESS, PORT];

/// `/rosout`'s type, which ros2-client publishes (not a table row).
const ROSOUT: (&str, &str) = ("/rosout", "rcl_interfaces/msg/Log");

/// The endpoint's settings from the assignments (the last of each wins):
/// `None` when switched off.
pub fn settings(assignments: &[Assignment]) -> Result<Option<BridgeConfig>, ParamError> {
    let mut enabled = true;
    let mut config = BridgeConfig::default();
    for a in assignments {
        let bad = |message: &str| ParamError::Value {
            name: a.name.clone(),
            origin: a.origin.clone(),
            message: message.to_string(),
        };
        match a.name.as_str() {
            ENABLED => {
                enabled = a
                    .value
                    .as_bool()
                    .ok_or_else(|| bad("must be true or false"))?
            }
            ADDRESS => {
                config.address = a
                    .value
                    .as_str()
                    .filter(|s| !s.is_empty())
                    .ok_or_else(|| bad("must be an address such as 127.0.0.1 or 0.0.0.0"))?
                    .to_string()
            }
            PORT => {
                config.port = a
                    .value
                    .as_i64()
                    .and_then(|p| u16::try_from(p).ok())
                    .ok_or_else(|| bad("must be an integer port in [0, 65535] (0: any free)"))?
            }
            _ => {}
        }
    }
    Ok(enabled.then_some(config))
}

/// The three parameters as declared (the endpoint's settings at start).
pub fn declared(config: Option<&BridgeConfig>) -> Vec<(String, ParameterValue)> {
    let c = config.cloned().unwrap_or_default();
    vec![
        (ENABLED.into(), ParameterValue::Boolean(config.is_some())),
        (ADDRESS.into(), ParameterValue::String(c.address)),
        (PORT.into(), ParameterValue::Integer(i64::from(c.port))),
    ]
}

/// The running endpoint and where each table row goes.
pub struct Foxglove {
    bridge: Bridge,
    tap: Tap,
    /// Per row of [`Topic::ALL`]: its channel, if published.
    rows: Vec<Option<usize>>,
}

impl Foxglove {
    /// Start on `config` with the node's published rows (`/clock` only
    /// when `sim_time`), `/rosout` (attached to `log`), its command rows
    /// and its parameters.
    pub async fn start(
        config: &BridgeConfig,
        id: &Identity,
        ros: &RosArgs,
        sim_time: bool,
        params: &ParameterServer,
        log: &mut Logger,
    ) -> Result<Foxglove, String> {
        let resolve = |t: &Topic| ros.resolve_topic(&id.name, &id.ns, t.name);
        let spec = |t: &Topic| -> Result<ChannelSpec, String> {
            let m = t.message;
            Ok(ChannelSpec {
                topic: resolve(t),
                type_name: m.name.to_string(),
                schema: bag::schema_of(
                    m.name,
                    m.definition,
                    m.dependencies,
                    MessageType::own_definition,
                )
                .map_err(|e| e.to_string())?,
            })
        };
        let mut published = Vec::new();
        let mut rows = Vec::new();
        for t in &Topic::ALL {
            // Command rows too: their schemas tell a client how to write
            // them (the node sends nothing on them).
            let shown = sim_time || t.name != Topic::CLOCK.name;
            rows.push(shown.then_some(published.len()));
            if shown {
                published.push(spec(t)?);
            }
        }
        let rosout = published.len();
        published.push(ChannelSpec {
            topic: ROSOUT.0.into(),
            type_name: ROSOUT.1.into(),
            schema: bag::schema_of(ROSOUT.1, None, &["builtin_interfaces/Time"], |_| None)
                .map_err(|e| e.to_string())?,
        });
        let accepted = Topic::ALL
            .iter()
            .filter(|t| t.role == TopicRole::Command)
            .map(spec)
            .collect::<Result<Vec<_>, _>>()?;
        let bridge = Bridge::start(config, &id.fq, &published, &accepted, Some(params.remote()))
            .await
            .map_err(|e| e.to_string())?;
        let tap = bridge.tap();
        log.attach_bridge(tap.clone(), rosout);
        Ok(Foxglove { bridge, tap, rows })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.bridge.port()
    }

    /// The channel of row `topic`, if it has one.
    fn channel(&self, topic: &Topic) -> Option<usize> {
        let row = Topic::ALL.iter().position(|t| t.name == topic.name)?;
        self.rows.get(row).copied().flatten()
    }

    /// Publish `msg` of row `topic` to the clients that want it.
    pub fn send<T: Serialize>(&self, topic: &Topic, msg: &T) {
        if let Some(index) = self.channel(topic) {
            self.tap.publish(index, msg);
        }
    }

    /// Whether a client has subscribed to the channel of `topic`.
    pub fn wants(&self, topic: &Topic) -> bool {
        self.channel(topic)
            .is_some_and(|index| self.tap.wants(index))
    }

    /// Send a message its DDS publisher sends as a ready CDR payload
    /// (`ros2_glue::serialized`) on the channel of `topic`, if a client
    /// wants it.
    pub fn send_payload(&self, topic: &Topic, payload: &[u8]) {
        if let Some(index) = self.channel(topic) {
            self.tap.publish_payload(index, payload);
        }
    }

    /// Hand the clients' messages to the command inboxes (judged at the
    /// next take, as a DDS peer's); a message for a topic without inbox is
    /// logged.
    pub fn deliver(&self, inboxes: &mut Inboxes, log: &Logger) {
        // The other way: what changed since the last tick, to the
        // clients subscribed to it.
        self.bridge.push_parameter_changes();
        for m in self.bridge.take_client_messages() {
            let delivered = inboxes.with_topic(&m.topic, |inbox| match &m.payload {
                Ok(cdr) => inbox.push_cdr(&m.source, cdr),
                Err(why) => {
                    inbox.push_unreadable(format!("{} (from {}): {why}", m.topic, m.source))
                }
            });
            if !delivered {
                log.warn(&format!(
                    "{} from {}: no such command topic",
                    m.topic, m.source
                ));
            }
        }
    }

    /// The endpoint's diagnostic status.
    pub fn status(&self, prefix: &str, hardware_id: &str) -> DiagnosticStatus {
        let BridgeStats {
            clients,
            sent,
            dropped,
            encode_failures,
            client_messages,
            client_refused,
        } = self.bridge.stats();
        let (level, message) = if dropped > 0 || encode_failures > 0 {
            (
                DiagnosticStatus::WARN,
                format!("{dropped} message(s) dropped for slow clients"),
            )
        } else {
            (DiagnosticStatus::OK, format!("{clients} client(s)"))
        };
        DiagnosticStatus {
            level,
            name: format!("{prefix}: foxglove"),
            message,
            hardware_id: hardware_id.to_string(),
            values: vec![
                KeyValue::new("port", self.port()),
                KeyValue::new("clients", clients),
                KeyValue::new("messages_sent", sent),
                KeyValue::new("messages_dropped", dropped),
                KeyValue::new("encode_failures", encode_failures),
                KeyValue::new("client_messages", client_messages),
                KeyValue::new("client_messages_refused", client_refused),
            ],
        }
    }

    /// Close the connections.
    pub async fn stop(self) {
        self.bridge.stop().await;
    }
}
