//! # Putting a recorded bag back on a graph
//!
//! [`Player`] publishes the messages of a [`Bag`] (read by
//! [`crate::bag_read`]) under their recorded topic names, types and QoS, as
//! recorded (the serialized CDR is sent as is, nothing is decoded), paced
//! at `rate` times the recorded log times, or as fast as the subscribers
//! allow at rate 0. Reliable topics are published with
//! [`WhenFull::Block`]: a message waits for room in the reader's window
//! and is never dropped; best-effort ones are sent once, as on the graph
//! they were recorded from. A bag without `/clock` gets one, published at
//! each message's log time (at most every [`CLOCK_PERIOD_NS`] of bag time),
//! so that `use_sim_time` peers see the bag's time.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{MessageTypeName, Name, Node, Publisher, QosProfile};
use serde::ser::SerializeTuple;
use serde::{Serialize, Serializer};

use crate::bag::{self, OfferedQos};
use crate::bag_read::{Bag, BagTopic};
use crate::foxglove::{Bridge, ChannelSpec, Tap};

/// Bag time between two `/clock` messages the player adds, ns.
pub const CLOCK_PERIOD_NS: u64 = 10_000_000;

/// A message payload already serialized as CDR (little endian), sent as
/// its bytes: a tuple of bytes has no length prefix in CDR and bytes no
/// alignment, so the serializer writes exactly these.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawCdr(pub Vec<u8>);

impl Serialize for RawCdr {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(self.0.len())?;
        for b in &self.0 {
            t.serialize_element(b)?;
        }
        t.end()
    }
}

/// A bag could not be played.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A recorded topic name is not a valid ROS name.
    #[error("topic `{name}`: {reason}")]
    Name {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// A recorded type name is not `pkg/msg/Type`.
    #[error("topic `{topic}`: type `{type_name}` is not pkg/msg/Type")]
    Type {
        /// The topic.
        topic: String,
        /// The type.
        type_name: String,
    },
    /// ros2-client refused a topic or publisher.
    #[error("topic `{topic}`: {reason}")]
    Create {
        /// The topic.
        topic: String,
        /// Why.
        reason: String,
    },
    /// A message could not be published.
    #[error("topic `{topic}`: publishing failed: {reason}")]
    Publish {
        /// The topic.
        topic: String,
        /// Why.
        reason: String,
    },
}

/// What a play did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PlayStats {
    /// Messages published, per topic name.
    pub published: BTreeMap<String, u64>,
    /// `/clock` messages the player added (the bag had none).
    pub clock_added: u64,
    /// Messages left out: big-endian CDR, or shorter than the CDR header.
    pub unplayable: u64,
    /// Bag time played, ns (last log time − first).
    pub duration_ns: u64,
}

/// The QoS a recorded offer is played with (reliable ones block when full).
pub fn played_qos(offered: Option<OfferedQos>) -> QosProfile {
    let o = offered.unwrap_or(OfferedQos::reliable(10));
    QosProfile::default()
        .reliability(match o.reliability {
            bag::Reliability::Reliable => Reliability::Reliable {
                when_full: WhenFull::Block,
            },
            bag::Reliability::BestEffort => Reliability::BestEffort,
        })
        .durability(match o.durability {
            bag::Durability::Volatile => Durability::Volatile,
            bag::Durability::TransientLocal => Durability::TransientLocal,
        })
        .history(History::KeepLast {
            depth: o.depth.max(1) as usize,
        })
}

fn create(node: &mut Node, topic: &BagTopic) -> Result<Publisher<RawCdr>, ReplayError> {
    let name = Name::parse(&topic.name).map_err(|e| ReplayError::Name {
        name: topic.name.clone(),
        reason: e.to_string(),
    })?;
    let mut parts = topic.type_name.split('/');
    let (pkg, ty) = match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some(p), Some("msg"), Some(t), None) if !p.is_empty() && !t.is_empty() => (p, t),
        _ => {
            return Err(ReplayError::Type {
                topic: topic.name.clone(),
                type_name: topic.type_name.clone(),
            })
        }
    };
    let qos = played_qos(topic.qos);
    let fail = |reason: String| ReplayError::Create {
        topic: topic.name.clone(),
        reason,
    };
    let t = node
        .create_topic(&name, MessageTypeName::new(pkg, ty), &qos)
        .map_err(|e| fail(format!("{e:?}")))?;
    node.create_publisher(&t, Some(qos))
        .map_err(|e| fail(format!("{e:?}")))
}

/// The publishers of a bag's topics on one node.
pub struct Player {
    /// Per bag topic (by index), its publisher; `None`: left out.
    publishers: Vec<Option<Publisher<RawCdr>>>,
    names: Vec<String>,
    /// `/clock`, when the bag has none.
    clock: Option<Publisher<RawCdr>>,
    /// A Foxglove endpoint that is shown what is played: its tap, each
    /// bag topic's channel, the added `/clock`'s channel.
    foxglove: Option<(Tap, Vec<Option<usize>>, Option<usize>)>,
}

/// The Foxglove channels of `bag`: its topics with their recorded schemas,
/// and the `/clock` a player adds when it has none.
pub fn channels(bag: &Bag) -> Vec<ChannelSpec> {
    let mut out: Vec<ChannelSpec> = bag
        .topics
        .iter()
        .map(|t| ChannelSpec {
            topic: t.name.clone(),
            type_name: t.type_name.clone(),
            schema: t.schema.clone(),
        })
        .collect();
    if bag.topic("/clock").is_none() {
        out.push(ChannelSpec {
            topic: "/clock".into(),
            type_name: "rosgraph_msgs/msg/Clock".into(),
            schema: bag::ros2msg_schema(
                bag::ROSGRAPH_MSGS_CLOCK,
                &[("builtin_interfaces/Time", bag::BUILTIN_INTERFACES_TIME)],
            ),
        });
    }
    out
}

impl Player {
    /// Publishers on `node` for every topic of `bag` except those in
    /// `skip` (full names), and for `/clock` when the bag has none.
    pub fn new(node: &mut Node, bag: &Bag, skip: &[String]) -> Result<Self, ReplayError> {
        let mut publishers = Vec::new();
        for t in &bag.topics {
            publishers.push(if skip.contains(&t.name) {
                None
            } else {
                Some(create(node, t)?)
            });
        }
        let clock = match bag.topic("/clock") {
            Some(_) => None,
            None => Some(create(
                node,
                &BagTopic {
                    name: "/clock".into(),
                    type_name: "rosgraph_msgs/msg/Clock".into(),
                    schema: String::new(),
                    qos: Some(OfferedQos::reliable(1)),
                },
            )?),
        };
        Ok(Self {
            publishers,
            names: bag.topics.iter().map(|t| t.name.clone()).collect(),
            clock,
            foxglove: None,
        })
    }

    /// Also show every played message (and the added `/clock`) on
    /// `bridge`'s channels of the same names ([`channels`]); topics it has
    /// no channel for are only played.
    pub fn show_on(&mut self, bridge: &Bridge) {
        let per_topic = self.names.iter().map(|n| bridge.channel(n)).collect();
        let clock = self.clock.as_ref().and_then(|_| bridge.channel("/clock"));
        self.foxglove = Some((bridge.tap(), per_topic, clock));
    }

    /// The played topics' names (the bag's, without those left out; not
    /// the `/clock` the player adds).
    pub fn topics(&self) -> impl Iterator<Item = &str> + '_ {
        self.names
            .iter()
            .zip(&self.publishers)
            .filter_map(|(n, p)| p.as_ref().map(|_| n.as_str()))
    }

    /// Subscribers matched on each played topic, by name.
    pub fn subscribers(&self, node: &Node) -> Vec<(String, usize)> {
        self.names
            .iter()
            .zip(&self.publishers)
            .filter_map(|(n, p)| {
                p.as_ref()
                    .map(|p| (n.clone(), p.get_subscription_count(node)))
            })
            .collect()
    }

    /// Play `bag` (the one the player was made for) at `rate` × recorded
    /// time (0: as fast as the subscribers allow).
    pub async fn play(&self, bag: &Bag, rate: f64) -> Result<PlayStats, ReplayError> {
        let mut stats = PlayStats::default();
        let Some(first) = bag.messages.first().map(|m| m.log_time_ns) else {
            return Ok(stats);
        };
        let start = Instant::now();
        let mut next_clock = first;
        for m in &bag.messages {
            let bag_ns = m.log_time_ns - first;
            if rate > 0.0 {
                let due = start + Duration::from_secs_f64(bag_ns as f64 * 1e-9 / rate);
                tokio::time::sleep_until(due.into()).await;
            }
            if let Some(clock) = &self.clock {
                if m.log_time_ns >= next_clock {
                    let c = clock_cdr(m.log_time_ns);
                    if let Some((tap, _, Some(channel))) = &self.foxglove {
                        if tap.wants(*channel) {
                            tap.publish_cdr(*channel, [&[0, 1, 0, 0][..], &c.0].concat());
                        }
                    }
                    publish(clock, "/clock", c).await?;
                    stats.clock_added += 1;
                    next_clock = m.log_time_ns + CLOCK_PERIOD_NS;
                }
            }
            let Some(Some(publisher)) = self.publishers.get(m.topic) else {
                continue;
            };
            // Only little-endian plain CDR goes out as is.
            if m.data.len() < 4 || m.data[..2] != [0, 1] {
                stats.unplayable += 1;
                continue;
            }
            let name = &self.names[m.topic];
            if let Some((tap, per_topic, _)) = &self.foxglove {
                if let Some(&Some(channel)) = per_topic.get(m.topic) {
                    if tap.wants(channel) {
                        tap.publish_cdr(channel, m.data.clone());
                    }
                }
            }
            publish(publisher, name, RawCdr(m.data[4..].to_vec())).await?;
            *stats.published.entry(name.clone()).or_default() += 1;
            stats.duration_ns = bag_ns;
        }
        Ok(stats)
    }
}

/// A `rosgraph_msgs/Clock` payload at `ns`.
fn clock_cdr(ns: u64) -> RawCdr {
    let sec = (ns / 1_000_000_000).min(i32::MAX as u64) as i32;
    let nanosec = (ns % 1_000_000_000) as u32;
    let mut v = sec.to_le_bytes().to_vec();
    v.extend_from_slice(&nanosec.to_le_bytes());
    RawCdr(v)
}

async fn publish(p: &Publisher<RawCdr>, topic: &str, msg: RawCdr) -> Result<(), ReplayError> {
    p.async_publish(msg)
        .await
        .map_err(|e| ReplayError::Publish {
            topic: topic.to_string(),
            reason: format!("{e:?}"),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_cdr_serializes_to_exactly_its_bytes() {
        // A struct of (u8, f64) laid out by CDR: 1 byte, 7 padding, 8 bytes.
        #[derive(Serialize)]
        struct M {
            a: u8,
            b: f64,
        }
        let full = bag::cdr(&M { a: 3, b: 1.5 }).unwrap();
        let raw = RawCdr(full[4..].to_vec());
        let again = cdr_encoding::to_vec::<RawCdr, byteorder::LittleEndian>(&raw).unwrap();
        assert_eq!(again, full[4..]);
        assert_eq!(again.len(), 16);
    }

    #[test]
    fn clock_payload_is_sec_and_nanosec() {
        assert_eq!(
            clock_cdr(2_500_000_000).0,
            [2, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d]
        );
    }

    #[test]
    fn recorded_qos_becomes_a_blocking_reliable_or_a_best_effort_profile() {
        let q = played_qos(Some(OfferedQos::best_effort(10)));
        assert_eq!(q.reliability, Reliability::BestEffort);
        let q = played_qos(Some(OfferedQos::reliable(1)));
        assert_eq!(
            q.reliability,
            Reliability::Reliable {
                when_full: WhenFull::Block
            }
        );
        assert_eq!(q.history, History::KeepLast { depth: 1 });
    }
}
