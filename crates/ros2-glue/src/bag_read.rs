//! # Reading a rosbag2 bag (MCAP storage), without DDS
//!
//! The other half of [`crate::bag`]: a bag folder's `*.mcap` files (in
//! name order, as rosbag2 splits them), each topic with its type, its
//! `ros2msg` schema text and the QoS its publisher offered (channel
//! metadata `offered_qos_profiles`), and every message as recorded
//! (serialized CDR, log time, publish time), in log-time order (the file
//! order among equal times). [`from_cdr`] decodes a message into any
//! [`serde::Deserialize`] struct laid out as its `.msg`.
//!
//! A bag is read whole into memory: each MCAP file may hold at most
//! [`MAX_FILE_BYTES`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::bag::{Durability, OfferedQos, Reliability};

/// Largest MCAP file read (it is read whole).
pub const MAX_FILE_BYTES: u64 = 4 << 30;

/// A bag could not be read.
#[derive(Debug, thiserror::Error)]
pub enum BagReadError {
    /// The folder (or file) could not be listed or read.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// The file system's error.
        source: std::io::Error,
    },
    /// The folder holds no `.mcap` file.
    #[error("{}: no .mcap file (not a rosbag2 MCAP bag)", .dir.display())]
    NoMcap {
        /// The folder.
        dir: PathBuf,
    },
    /// An MCAP file is larger than [`MAX_FILE_BYTES`].
    #[error("{}: {bytes} bytes, more than the {MAX_FILE_BYTES} read at once", .path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size.
        bytes: u64,
    },
    /// An MCAP file is not valid.
    #[error("{}: {source}", .path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The MCAP reader's error.
        source: mcap::McapError,
    },
    /// The same topic has two types in the bag.
    #[error("topic {topic}: type {first} and then {second}")]
    TypeChange {
        /// The topic.
        topic: String,
        /// The type seen first.
        first: String,
        /// The other.
        second: String,
    },
}

/// A message could not be decoded from CDR.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    /// Shorter than the 4-byte encapsulation header.
    #[error("{0} bytes: no CDR encapsulation header")]
    Short(usize),
    /// An encapsulation other than plain CDR.
    #[error("encapsulation {0:02x} {1:02x}: not plain CDR (00 00 or 00 01)")]
    Encapsulation(u8, u8),
    /// The payload does not decode as the type.
    #[error("CDR payload: {0}")]
    Payload(#[from] cdr_encoding::Error),
}

/// Decode ROS 2 CDR (encapsulation header, then the payload, either
/// endianness) into `T`.
pub fn from_cdr<T: DeserializeOwned>(data: &[u8]) -> Result<T, CdrError> {
    let (header, payload) = data
        .split_first_chunk::<4>()
        .ok_or(CdrError::Short(data.len()))?;
    let value = match (header[0], header[1]) {
        (0, 1) => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(payload)?.0,
        (0, 0) => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(payload)?.0,
        (a, b) => return Err(CdrError::Encapsulation(a, b)),
    };
    Ok(value)
}

/// A topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagTopic {
    /// Fully qualified name.
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// The `ros2msg` schema text (empty when the bag has none).
    pub schema: String,
    /// The QoS offered when it was recorded (the first profile of
    /// `offered_qos_profiles`); `None` when the bag does not say.
    pub qos: Option<OfferedQos>,
}

/// One recorded message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagMessage {
    /// Index of its topic in [`Bag::topics`].
    pub topic: usize,
    /// Log (receive) time, ns.
    pub log_time_ns: u64,
    /// Publish time, ns.
    pub publish_time_ns: u64,
    /// Serialized CDR, encapsulation header included.
    pub data: Vec<u8>,
}

/// A bag read into memory.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Bag {
    /// Every topic, in the order first seen.
    pub topics: Vec<BagTopic>,
    /// Every message, by log time.
    pub messages: Vec<BagMessage>,
}

impl Bag {
    /// Read the bag folder `dir` (or one `.mcap` file).
    pub fn read(dir: &Path) -> Result<Self, BagReadError> {
        let files = mcap_files(dir)?;
        let mut bag = Bag::default();
        let mut by_name: BTreeMap<String, usize> = BTreeMap::new();
        for path in &files {
            let io = |source| BagReadError::Io {
                path: path.clone(),
                source,
            };
            let bytes = std::fs::metadata(path).map_err(io)?.len();
            if bytes > MAX_FILE_BYTES {
                return Err(BagReadError::TooLarge {
                    path: path.clone(),
                    bytes,
                });
            }
            let buf = std::fs::read(path).map_err(io)?;
            let mcap_err = |source| BagReadError::Mcap {
                path: path.clone(),
                source,
            };
            for m in mcap::MessageStream::new(&buf).map_err(mcap_err)? {
                let m = m.map_err(mcap_err)?;
                let type_name = m
                    .channel
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default();
                let topic = match by_name.get(&m.channel.topic) {
                    Some(&i) => {
                        let known = &bag.topics[i];
                        if known.type_name != type_name {
                            return Err(BagReadError::TypeChange {
                                topic: known.name.clone(),
                                first: known.type_name.clone(),
                                second: type_name,
                            });
                        }
                        i
                    }
                    None => {
                        let schema = m
                            .channel
                            .schema
                            .as_ref()
                            .map(|s| String::from_utf8_lossy(&s.data).into_owned())
                            .unwrap_or_default();
                        let qos = m
                            .channel
                            .metadata
                            .get("offered_qos_profiles")
                            .and_then(|y| parse_qos(y));
                        bag.topics.push(BagTopic {
                            name: m.channel.topic.clone(),
                            type_name,
                            schema,
                            qos,
                        });
                        by_name.insert(m.channel.topic.clone(), bag.topics.len() - 1);
                        bag.topics.len() - 1
                    }
                };
                bag.messages.push(BagMessage {
                    topic,
                    log_time_ns: m.log_time,
                    publish_time_ns: m.publish_time,
                    data: m.data.into_owned(),
                });
            }
        }
        // Stable: the file order stays among equal times.
        bag.messages.sort_by_key(|m| m.log_time_ns);
        Ok(bag)
    }

    /// The index of topic `name`.
    pub fn topic(&self, name: &str) -> Option<usize> {
        self.topics.iter().position(|t| t.name == name)
    }

    /// The messages of topic `name`, by log time.
    pub fn messages_of<'a>(&'a self, name: &str) -> impl Iterator<Item = &'a BagMessage> + 'a {
        let index = self.topic(name);
        self.messages.iter().filter(move |m| Some(m.topic) == index)
    }
}

/// The `.mcap` files of a bag folder, in name order (or the file itself).
fn mcap_files(dir: &Path) -> Result<Vec<PathBuf>, BagReadError> {
    if dir.is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let io = |source| BagReadError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.extension().is_some_and(|e| e == "mcap") {
            files.push(path);
        }
    }
    if files.is_empty() {
        return Err(BagReadError::NoMcap {
            dir: dir.to_path_buf(),
        });
    }
    files.sort();
    Ok(files)
}

/// The first profile of rosbag2's `offered_qos_profiles` YAML (a list, or
/// since Jazzy's writer sometimes a string holding one); `None` when it
/// cannot be read.
fn parse_qos(yaml: &str) -> Option<OfferedQos> {
    let v: serde_yaml::Value = serde_yaml::from_str(yaml).ok()?;
    let p = match &v {
        serde_yaml::Value::Sequence(s) => s.first()?.clone(),
        serde_yaml::Value::String(s) => serde_yaml::from_str::<serde_yaml::Value>(s)
            .ok()?
            .as_sequence()?
            .first()?
            .clone(),
        _ => return None,
    };
    let reliability = match p.get("reliability")? {
        serde_yaml::Value::String(s) if s == "best_effort" => Reliability::BestEffort,
        serde_yaml::Value::Number(n) if n.as_u64() == Some(2) => Reliability::BestEffort,
        _ => Reliability::Reliable,
    };
    let durability = match p.get("durability") {
        Some(serde_yaml::Value::String(s)) if s == "transient_local" => Durability::TransientLocal,
        Some(serde_yaml::Value::Number(n)) if n.as_u64() == Some(1) => Durability::TransientLocal,
        _ => Durability::Volatile,
    };
    let depth = p
        .get("depth")
        .and_then(|d| d.as_u64())
        .and_then(|d| u32::try_from(d).ok())
        .unwrap_or(10);
    Some(OfferedQos {
        depth,
        reliability,
        durability,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::{self, BagOptions, BagWriter, TopicSpec};
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    struct Time {
        sec: i32,
        nanosec: u32,
    }
    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    struct Clock {
        clock: Time,
    }
    #[derive(Debug, Serialize, Deserialize, PartialEq)]
    struct Named {
        value: f64,
        name: String,
    }

    #[test]
    fn what_the_writer_wrote_reads_back_in_time_order_with_its_qos() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b");
        let mut w = BagWriter::create(&path, &BagOptions::new("test")).unwrap();
        let schema = bag::ros2msg_schema(
            bag::ROSGRAPH_MSGS_CLOCK,
            &[("builtin_interfaces/Time", bag::BUILTIN_INTERFACES_TIME)],
        );
        let clock = w
            .add_topic(&TopicSpec {
                name: "/clock",
                type_name: "rosgraph_msgs/msg/Clock",
                schema: &schema,
                qos: OfferedQos::reliable(1),
            })
            .unwrap();
        let named = w
            .add_topic(&TopicSpec {
                name: "/x/named",
                type_name: "pkg/msg/Named",
                schema: "float64 value\nstring name\n",
                qos: OfferedQos::best_effort(7),
            })
            .unwrap();
        let n = |value: f64| Named {
            value,
            name: "abc".into(),
        };
        w.write(named, 20, &n(2.5)).unwrap();
        w.write(
            clock,
            10,
            &Clock {
                clock: Time {
                    sec: 0,
                    nanosec: 10,
                },
            },
        )
        .unwrap();
        w.write(named, 20, &n(3.5)).unwrap();
        w.finish().unwrap();

        let bag = Bag::read(&path).unwrap();
        assert_eq!(bag.topics.len(), 2);
        assert_eq!(bag.topics[0].name, "/x/named");
        assert_eq!(bag.topics[0].type_name, "pkg/msg/Named");
        assert_eq!(bag.topics[0].qos, Some(OfferedQos::best_effort(7)));
        assert_eq!(bag.topics[1].qos, Some(OfferedQos::reliable(1)));
        assert_eq!(bag.topics[1].schema, schema);
        let times: Vec<u64> = bag.messages.iter().map(|m| m.log_time_ns).collect();
        assert_eq!(times, [10, 20, 20]);
        let values: Vec<f64> = bag
            .messages_of("/x/named")
            .map(|m| from_cdr::<Named>(&m.data).unwrap().value)
            .collect();
        assert_eq!(values, [2.5, 3.5]);
        let c: Clock = from_cdr(&bag.messages[0].data).unwrap();
        assert_eq!(
            c.clock,
            Time {
                sec: 0,
                nanosec: 10
            }
        );
    }

    #[test]
    fn not_a_bag_is_refused_with_the_folder_named() {
        let dir = tempfile::tempdir().unwrap();
        let e = Bag::read(dir.path()).unwrap_err();
        assert!(matches!(e, BagReadError::NoMcap { .. }), "{e}");
        assert!(e.to_string().contains("no .mcap file"));
    }

    #[test]
    fn bad_cdr_is_an_error_not_a_panic() {
        assert!(matches!(
            from_cdr::<Named>(&[0, 1]),
            Err(CdrError::Short(2))
        ));
        assert!(matches!(
            from_cdr::<Named>(&[0, 9, 0, 0, 1]),
            Err(CdrError::Encapsulation(0, 9))
        ));
        assert!(from_cdr::<Named>(&[0, 1, 0, 0, 1, 2]).is_err());
    }
}
