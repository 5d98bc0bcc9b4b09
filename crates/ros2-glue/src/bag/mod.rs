//! # A rosbag2 bag writer (MCAP storage), without DDS
//!
//! Writes what a set of publishers would have published into a bag that
//! `ros2 bag play`, `ros2 bag info`, Foxglove and the `rosbags` library
//! read: one folder `DIR` holding `DIR_0.mcap` and rosbag2's
//! `metadata.yaml` (version 9).
//!
//! - every message is ROS 2 CDR: the encapsulation header `00 01 00 00`
//!   (CDR, little endian), then the payload serialized by `cdr-encoding`
//!   from any [`serde::Serialize`] struct laid out as its `.msg`
//!   ([`BagWriter::write`]), or written field by field with [`CdrWriter`]
//!   (the same bytes; a large `float64[]` in one copy) and handed over
//!   whole ([`BagWriter::write_cdr`]);
//! - every type has a `ros2msg` schema: its definition, then each
//!   dependency under `MSG: pkg/Type` ([`ros2msg_schema`]);
//! - every channel carries the QoS the publisher offered
//!   ([`OfferedQos`]), in rosbag2's YAML, as channel metadata
//!   `offered_qos_profiles` and again in `metadata.yaml`.
//!
//! The writer knows topics only by what the caller declares
//! ([`TopicSpec`]): names, type names, schema texts, QoS. Log and publish
//! times are whatever the caller passes (ns; simulated time in a
//! recording of a simulation).
//!
//! ```no_run
//! use ros2_glue::bag::{self, BagOptions, BagWriter, OfferedQos, TopicSpec};
//!
//! #[derive(serde::Serialize)]
//! struct Time { sec: i32, nanosec: u32 }
//! #[derive(serde::Serialize)]
//! struct Clock { clock: Time }
//!
//! # fn main() -> Result<(), bag::BagError> {
//! let options = BagOptions::new("my-tool 1.0");
//! let mut writer = BagWriter::create("out/my_bag".as_ref(), &options)?;
//! let schema = bag::ros2msg_schema(
//!     bag::ROSGRAPH_MSGS_CLOCK,
//!     &[("builtin_interfaces/Time", bag::BUILTIN_INTERFACES_TIME)],
//! );
//! let clock = writer.add_topic(&TopicSpec {
//!     name: "/clock",
//!     type_name: "rosgraph_msgs/msg/Clock",
//!     schema: &schema,
//!     qos: OfferedQos::reliable(1),
//! })?;
//! writer.write(clock, 10_000_000, &Clock { clock: Time { sec: 0, nanosec: 10_000_000 } })?;
//! let summary = writer.finish()?;
//! assert_eq!(summary.message_count, 1);
//! # Ok(())
//! # }
//! ```

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use serde::Serialize;

mod cdr_writer;
mod file;
mod qos;
mod schema;

pub use cdr_writer::{CdrLengthError, CdrWriter};
use file::AppendedFile;

pub use qos::{Durability, OfferedQos, Reliability};
pub use schema::{
    ros2msg_schema, schema_of, standard_definition, strip_msg, SchemaError,
    BUILTIN_INTERFACES_TIME, DIAGNOSTIC_MSGS_DIAGNOSTIC_ARRAY, DIAGNOSTIC_MSGS_DIAGNOSTIC_STATUS,
    DIAGNOSTIC_MSGS_KEY_VALUE, RCL_INTERFACES_LOG, ROSGRAPH_MSGS_CLOCK, STD_MSGS_HEADER,
};

/// Size of the write buffer in front of the MCAP file, for the records
/// between chunks: a chunk (assembled whole by the MCAP writer, about
/// `mcap::WriteOptions::DEFAULT_CHUNK_SIZE`, 1 MiB) goes past it in one
/// write.
const BUFFER_BYTES: usize = 64 << 10;

/// A bag could not be written.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The bag folder is there already (a bag is never overwritten).
    #[error("{}: already exists", .dir.display())]
    Exists {
        /// The bag folder.
        dir: PathBuf,
    },
    /// The bag folder's path ends without a name (the MCAP file is named
    /// after it).
    #[error("{}: needs a folder name", .dir.display())]
    NoFolderName {
        /// The bag folder.
        dir: PathBuf,
    },
    /// The bag folder could not be created.
    #[error("{}: {source}", .dir.display())]
    CreateDir {
        /// The bag folder.
        dir: PathBuf,
        /// The file system's error.
        source: std::io::Error,
    },
    /// A file of the bag could not be created or written.
    #[error("{}: {source}", .path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// The file system's error.
        source: std::io::Error,
    },
    /// The MCAP file could not be started, declared into or finished.
    #[error("{}: {}", .path.display(), describe(.source))]
    Mcap {
        /// The MCAP file.
        path: PathBuf,
        /// The MCAP writer's error.
        source: mcap::McapError,
    },
    /// A message could not be written into the MCAP file.
    #[error("writing the MCAP file: {}", describe(.0))]
    Write(#[source] mcap::McapError),
    /// The file system is full (ENOSPC): the bag stops at its last
    /// complete chunk.
    #[error("{}: no space left on the device (ENOSPC): the bag is cut short", .path.display())]
    NoSpace {
        /// The file being written.
        path: PathBuf,
    },
    /// A message could not be serialized as CDR.
    #[error("CDR serialization: {0}")]
    Cdr(#[from] cdr_encoding::Error),
    /// A message written by hand ([`CdrWriter`]) had a field too long.
    #[error("CDR: {0}")]
    CdrLength(#[from] CdrLengthError),
    /// A [`TopicId`] that this writer did not hand out.
    #[error("topic #{0} was not added to this bag")]
    UnknownTopic(usize),
}

/// An MCAP error with the I/O error under it (the crate's own text says
/// only "I/O error from writing, or reading a compression stream").
fn describe(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => format!("{e}: {io}"),
        e => e.to_string(),
    }
}

fn is_no_space(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::StorageFull
}

/// A file error, or [`BagError::NoSpace`] when the disk is full.
fn file_error(path: &Path, source: std::io::Error) -> BagError {
    if is_no_space(&source) {
        BagError::NoSpace {
            path: path.to_path_buf(),
        }
    } else {
        BagError::File {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// An MCAP error of `path`, or [`BagError::NoSpace`] when the disk is full.
fn mcap_error(path: &Path, source: mcap::McapError) -> BagError {
    match &source {
        mcap::McapError::Io(io) if is_no_space(io) => BagError::NoSpace {
            path: path.to_path_buf(),
        },
        _ => BagError::Mcap {
            path: path.to_path_buf(),
            source,
        },
    }
}

/// ROS 2 CDR of a message: the encapsulation header (CDR little endian,
/// `00 01 00 00`), then the payload.
pub fn cdr<T: Serialize>(msg: &T) -> Result<Vec<u8>, BagError> {
    let mut buf = vec![0x00, 0x01, 0x00, 0x00];
    cdr_encoding::to_writer::<T, byteorder::LittleEndian, _>(&mut buf, msg)?;
    Ok(buf)
}

/// Settings of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagOptions {
    /// The MCAP header's `library` (the writing program and version).
    pub library: String,
    /// `ros_distro` of `metadata.yaml`.
    pub ros_distro: String,
}

impl BagOptions {
    /// A bag written by `library`, for ROS 2 Jazzy.
    pub fn new(library: impl Into<String>) -> Self {
        Self {
            library: library.into(),
            ros_distro: "jazzy".to_string(),
        }
    }
}

/// A topic of the bag, as its publisher declared it.
#[derive(Debug, Clone, Copy)]
pub struct TopicSpec<'a> {
    /// Fully qualified name (`/ns/name`).
    pub name: &'a str,
    /// ROS 2 type name (`pkg/msg/Type`).
    pub type_name: &'a str,
    /// The type's `ros2msg` schema text (see [`ros2msg_schema`]).
    pub schema: &'a str,
    /// The QoS the publisher offered.
    pub qos: OfferedQos,
}

/// A topic added to a [`BagWriter`], to write its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicId(usize);

/// A topic and how many messages it got.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicCount {
    /// Fully qualified name.
    pub name: String,
    /// Messages written.
    pub count: u64,
}

/// A file of a finished bag as it was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WrittenFile {
    /// Its path.
    pub path: PathBuf,
    /// Its size.
    pub bytes: u64,
    /// CRC-32 (IEEE) of its bytes.
    pub crc32: u32,
}

/// What a finished bag holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BagSummary {
    /// The MCAP file.
    pub mcap_path: PathBuf,
    /// The `metadata.yaml` file.
    pub metadata_path: PathBuf,
    /// Both files (MCAP, then `metadata.yaml`), as written: a caller's
    /// manifest needs not read them back.
    pub files: Vec<WrittenFile>,
    /// Every topic, in the order added.
    pub topics: Vec<TopicCount>,
    /// Messages on all topics.
    pub message_count: u64,
    /// Earliest log time, ns (0 in a bag without messages).
    pub starting_time_ns: u64,
    /// Latest log time − earliest, ns.
    pub duration_ns: u64,
}

/// How a finished bag's files are synced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FinishSync {
    /// The MCAP file, then `metadata.yaml` ([`BagWriter::finish`]).
    EachFile,
    /// Both at once ([`BagWriter::finish_overlapped`]).
    Overlapped,
}

struct TopicRecord {
    name: String,
    type_name: String,
    qos: OfferedQos,
    channel: u16,
    count: u64,
}

/// A bag being written: [`BagWriter::create`], [`BagWriter::add_topic`]
/// for each topic, [`BagWriter::write`] for each message,
/// [`BagWriter::finish`].
pub struct BagWriter {
    writer: mcap::Writer<BufWriter<AppendedFile>>,
    dir: PathBuf,
    file_name: String,
    path: PathBuf,
    ros_distro: String,
    custom_data: BTreeMap<String, String>,
    topics: Vec<TopicRecord>,
    first: Option<u64>,
    last: u64,
}

impl BagWriter {
    /// Create the bag folder `dir` (it must not exist; its parents are
    /// created) and start `dir/NAME_0.mcap` in it, `NAME` being the
    /// folder's name: uncompressed, MCAP profile `ros2`.
    pub fn create(dir: &Path, options: &BagOptions) -> Result<Self, BagError> {
        if dir.exists() {
            return Err(BagError::Exists {
                dir: dir.to_path_buf(),
            });
        }
        let stem = dir
            .file_name()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty())
            .ok_or_else(|| BagError::NoFolderName {
                dir: dir.to_path_buf(),
            })?;
        std::fs::create_dir_all(dir).map_err(|source| BagError::CreateDir {
            dir: dir.to_path_buf(),
            source,
        })?;
        Self::create_in(dir, stem, options)
    }

    /// Start the bag `name` (its file `name_0.mcap`, which must not exist)
    /// in the existing folder `dir`, whatever that folder is called: a
    /// caller that writes a bag under a temporary folder name and renames
    /// the folder to `name` when complete, so that the bag's final path
    /// never holds a half-written bag.
    pub fn create_in(dir: &Path, name: &str, options: &BagOptions) -> Result<Self, BagError> {
        if name.is_empty() || name.contains(['/', '\\']) {
            return Err(BagError::NoFolderName {
                dir: dir.join(name),
            });
        }
        let file_name = format!("{name}_0.mcap");
        let path = dir.join(&file_name);
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&path)
            .map_err(|source| file_error(&path, source))?;
        // Without seeking, each chunk is assembled in memory and written
        // once: the same bytes as a chunk whose header is patched in place,
        // with the file only ever appended to.
        let writer = mcap::WriteOptions::new()
            .compression(None)
            .profile("ros2")
            .library(options.library.as_str())
            .disable_seeking(true)
            .create(BufWriter::with_capacity(
                BUFFER_BYTES,
                AppendedFile::new(file, &path),
            ))
            .map_err(|source| mcap_error(&path, source))?;
        Ok(Self {
            writer,
            dir: dir.to_path_buf(),
            file_name,
            path,
            ros_distro: options.ros_distro.clone(),
            custom_data: BTreeMap::new(),
            topics: Vec::new(),
            first: None,
            last: 0,
        })
    }

    /// The bag folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The bag's file name (`NAME_0.mcap`).
    pub fn file_name(&self) -> &str {
        &self.file_name
    }

    /// Set an entry of `metadata.yaml`'s `custom_data` (rosbag2's free
    /// map of strings), e.g. why a recording stopped early.
    pub fn set_custom_data(&mut self, key: &str, value: &str) {
        self.custom_data.insert(key.to_string(), value.to_string());
    }

    /// Declare a topic: its schema (shared by topics of the same type) and
    /// its channel, message encoding `cdr`, with the offered QoS as channel
    /// metadata `offered_qos_profiles`.
    pub fn add_topic(&mut self, spec: &TopicSpec<'_>) -> Result<TopicId, BagError> {
        let path = self.path.clone();
        let mcap_err = |source| mcap_error(&path, source);
        let schema_id = self
            .writer
            .add_schema(spec.type_name, "ros2msg", spec.schema.as_bytes())
            .map_err(mcap_err)?;
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_string(), spec.qos.yaml(""));
        let channel = self
            .writer
            .add_channel(schema_id, spec.name, "cdr", &meta)
            .map_err(mcap_err)?;
        self.topics.push(TopicRecord {
            name: spec.name.to_string(),
            type_name: spec.type_name.to_string(),
            qos: spec.qos,
            channel,
            count: 0,
        });
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Write one message on `topic`, serialized as CDR ([`cdr`]), logged
    /// and published at `time_ns`; its sequence number is the topic's
    /// message count so far.
    pub fn write<T: Serialize>(
        &mut self,
        topic: TopicId,
        time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let data = cdr(msg)?;
        self.write_cdr(topic, time_ns, &data)
    }

    /// [`Self::write`] of a message already serialized as ROS 2 CDR
    /// (encapsulation header included).
    pub fn write_cdr(&mut self, topic: TopicId, time_ns: u64, data: &[u8]) -> Result<(), BagError> {
        let header = self.next_header(topic, time_ns)?;
        let written = self.writer.write_to_known_channel(&header, data);
        self.count_written(topic, time_ns, written)
    }

    /// [`Self::write_cdr`] of the message that `fill` appends to the buffer
    /// it is given (encapsulation header included): straight into the MCAP
    /// chunk, the bytes of a large message copied once less.
    pub fn write_cdr_with<E>(
        &mut self,
        topic: TopicId,
        time_ns: u64,
        fill: impl FnOnce(&mut Vec<u8>) -> Result<(), E>,
    ) -> Result<(), BagError>
    where
        BagError: From<E>,
    {
        let header = self.next_header(topic, time_ns)?;
        // The filler's error, kept with its type (an io::Error carries it
        // through the MCAP writer).
        let mut failed = None;
        let written = self.writer.write_to_known_channel_with(&header, |buf| {
            fill(buf).map_err(|e| {
                failed = Some(e);
                std::io::Error::other("the message could not be serialized")
            })
        });
        if let Some(e) = failed {
            return Err(e.into());
        }
        self.count_written(topic, time_ns, written)
    }

    /// The MCAP header of the next message on `topic`, logged and published
    /// at `time_ns`.
    fn next_header(&self, topic: TopicId, time_ns: u64) -> Result<MessageHeader, BagError> {
        let record = self
            .topics
            .get(topic.0)
            .ok_or(BagError::UnknownTopic(topic.0))?;
        Ok(MessageHeader {
            channel_id: record.channel,
            // rosbag2 numbers each channel's messages; MCAP has 32 bits.
            sequence: record.count as u32,
            log_time: time_ns,
            publish_time: time_ns,
        })
    }

    /// The MCAP writer's answer to a message on `topic` at `time_ns`: the
    /// message counted, or the error as ours.
    fn count_written(
        &mut self,
        topic: TopicId,
        time_ns: u64,
        written: Result<(), mcap::McapError>,
    ) -> Result<(), BagError> {
        written.map_err(|e| match mcap_error(&self.path, e) {
            BagError::Mcap { source, .. } => BagError::Write(source),
            e => e,
        })?;
        if let Some(record) = self.topics.get_mut(topic.0) {
            record.count += 1;
        }
        self.first = Some(self.first.map_or(time_ns, |f| f.min(time_ns)));
        self.last = self.last.max(time_ns);
        Ok(())
    }

    /// Every topic so far with its message count, in the order added.
    pub fn topics(&self) -> impl Iterator<Item = TopicCount> + '_ {
        self.topics.iter().map(|t| TopicCount {
            name: t.name.clone(),
            count: t.count,
        })
    }

    /// Finish the MCAP file (summary, footer) and sync it, then write
    /// `metadata.yaml` and sync it: on disk, the metadata never names an
    /// MCAP file that is not complete.
    pub fn finish(self) -> Result<BagSummary, BagError> {
        self.finish_as(FinishSync::EachFile, |_| ())
            .map(|(summary, ())| summary)
    }

    /// [`Self::finish`] with the two syncs at once, their waits
    /// overlapping: for a bag in a folder that the caller publishes (renames
    /// into place) only after this returns, as until then a crash may leave
    /// `metadata.yaml` naming an MCAP file that is not complete.
    pub fn finish_overlapped(self) -> Result<BagSummary, BagError> {
        self.finish_overlapped_with(|_| ())
            .map(|(summary, ())| summary)
    }

    /// [`Self::finish_overlapped`] that also runs `alongside` with the
    /// summary once `metadata.yaml` is written, while its sync and the MCAP
    /// file's still run (say the folder's manifest, written and synced in
    /// the same wait); it returns when all three are done. Their result
    /// comes back with the summary; a failed sync is returned as the error
    /// whatever `alongside` did.
    pub fn finish_overlapped_with<T>(
        self,
        alongside: impl FnOnce(&BagSummary) -> T,
    ) -> Result<(BagSummary, T), BagError> {
        self.finish_as(FinishSync::Overlapped, alongside)
    }

    fn finish_as<T>(
        mut self,
        sync: FinishSync,
        alongside: impl FnOnce(&BagSummary) -> T,
    ) -> Result<(BagSummary, T), BagError> {
        self.writer
            .finish()
            .map_err(|source| mcap_error(&self.path, source))?;
        let metadata = self.metadata_yaml();
        // The MCAP writer hashed every byte it wrote (third_party/mcap).
        let mcap_crc = self.writer.file_crc().ok_or_else(|| BagError::Mcap {
            path: self.path.clone(),
            source: mcap::McapError::Io(std::io::Error::other(
                "the MCAP writer kept no CRC of the file",
            )),
        })?;
        let file_err = |path: &Path| {
            let path = path.to_path_buf();
            move |source| file_error(&path, source)
        };
        let Self {
            writer,
            dir,
            path,
            topics,
            first,
            last,
            ..
        } = self;
        let mcap_file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| file_err(&path)(e.into_error()))?;
        let mcap_bytes = mcap_file.len();
        // Synced on the descriptor that wrote it, which is told of any
        // write-back error since it was opened.
        let (mcap_file, background) = mcap_file.into_file();
        let metadata_path = dir.join("metadata.yaml");
        let files = vec![
            WrittenFile {
                path: path.clone(),
                bytes: mcap_bytes,
                crc32: mcap_crc,
            },
            WrittenFile {
                path: metadata_path.clone(),
                bytes: metadata.len() as u64,
                crc32: crc32fast::hash(metadata.as_bytes()),
            },
        ];
        let starting_time_ns = first.unwrap_or(0);
        let summary = BagSummary {
            mcap_path: path.clone(),
            metadata_path: metadata_path.clone(),
            files,
            message_count: topics.iter().map(|t| t.count).sum(),
            topics: topics
                .into_iter()
                .map(|t| TopicCount {
                    name: t.name,
                    count: t.count,
                })
                .collect(),
            starting_time_ns,
            duration_ns: last.saturating_sub(starting_time_ns),
        };
        let write_metadata = || {
            let mut f = File::create(&metadata_path).map_err(file_err(&metadata_path))?;
            f.write_all(metadata.as_bytes())
                .and_then(|()| f.sync_all())
                .map_err(file_err(&metadata_path))
        };
        let done = match sync {
            FinishSync::EachFile => {
                // On disk before the metadata names it.
                mcap_file.sync_all().map_err(file_err(&path))?;
                background.into_iter().for_each(file::BackgroundSync::stop);
                write_metadata()?;
                alongside(&summary)
            }
            FinishSync::Overlapped => std::thread::scope(|s| {
                let joined = |t: std::thread::ScopedJoinHandle<'_, std::io::Result<()>>| {
                    t.join()
                        .unwrap_or_else(|_| Err(std::io::Error::other("the sync thread panicked")))
                };
                let mcap_synced = s.spawn(|| mcap_file.sync_all());
                // Written here, synced beside the MCAP file and `alongside`.
                let written = File::create(&metadata_path)
                    .and_then(|mut f| f.write_all(metadata.as_bytes()).map(|()| f))
                    .map(|f| (s.spawn(move || f.sync_all()), alongside(&summary)));
                let metadata_synced = written.and_then(|(t, done)| joined(t).map(|()| done));
                let mcap_synced = joined(mcap_synced);
                background.into_iter().for_each(file::BackgroundSync::stop);
                mcap_synced.map_err(file_err(&path))?;
                metadata_synced.map_err(file_err(&metadata_path))
            })?,
        };
        Ok((summary, done))
    }

    /// rosbag2's `metadata.yaml` (version 9, one file, no compression).
    fn metadata_yaml(&self) -> String {
        let file = &self.file_name;
        let start = self.first.unwrap_or(0);
        let duration = self.last.saturating_sub(start);
        let total: u64 = self.topics.iter().map(|t| t.count).sum();
        // Writing into a String cannot fail.
        let mut y = String::from("rosbag2_bagfile_information:\n");
        y += "  compression_format: ''\n  compression_mode: ''\n";
        if self.custom_data.is_empty() {
            y += "  custom_data: {}\n";
        } else {
            y += "  custom_data:\n";
            for (k, v) in &self.custom_data {
                let _ = writeln!(y, "    {}: {}", yaml_quoted(k), yaml_quoted(v));
            }
        }
        let _ = write!(y, "  duration:\n    nanoseconds: {duration}\n");
        let _ = write!(
            y,
            "  files:\n  - duration:\n      nanoseconds: {duration}\n    message_count: {total}\n    \
             path: {file}\n    starting_time:\n      nanoseconds_since_epoch: {start}\n"
        );
        let _ = writeln!(y, "  message_count: {total}");
        let _ = write!(
            y,
            "  relative_file_paths:\n  - {file}\n  ros_distro: {}\n",
            self.ros_distro
        );
        let _ = write!(
            y,
            "  starting_time:\n    nanoseconds_since_epoch: {start}\n"
        );
        y += "  storage_identifier: mcap\n  topics_with_message_count:\n";
        for t in &self.topics {
            let _ = write!(
                y,
                "  - message_count: {}\n    topic_metadata:\n      name: {}\n      \
                 offered_qos_profiles:\n{}\n      serialization_format: cdr\n      type: {}\n      \
                 type_description_hash: ''\n",
                t.count,
                t.name,
                t.qos.yaml("      "),
                t.type_name
            );
        }
        y += "  version: 9\n";
        y
    }
}

/// A string as a single-quoted YAML scalar (quotes doubled).
fn yaml_quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''").replace('\n', " "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdr_has_the_little_endian_encapsulation_header() {
        #[derive(Serialize)]
        struct Time {
            sec: i32,
            nanosec: u32,
        }
        let bytes = cdr(&Time { sec: 1, nanosec: 2 }).unwrap();
        assert_eq!(bytes, [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
    }

    #[test]
    fn a_message_serialized_into_the_chunk_has_the_bytes_of_one_handed_over() {
        let dir = tempfile::tempdir().unwrap();
        let spec = TopicSpec {
            name: "/b",
            type_name: "test_msgs/msg/Block",
            schema: "float64[] data\n",
            qos: OfferedQos::reliable(1),
        };
        let payload = |k: u32| -> Vec<u8> {
            let n = if k.is_multiple_of(5) {
                3
            } else {
                9000 + 37 * k as usize
            };
            (0..n).map(|i| (i as u32 * 31 + k) as u8).collect()
        };
        let write = |name: &str, in_place: bool| {
            let mut bag = BagWriter::create(&dir.path().join(name), &BagOptions::new("t")).unwrap();
            let topic = bag.add_topic(&spec).unwrap();
            for k in 0..300_u32 {
                let data = payload(k);
                if in_place {
                    if k % 7 == 3 {
                        // A payload that fails leaves nothing behind.
                        let failed = bag.write_cdr_with(topic, 5, |buf| {
                            buf.extend_from_slice(&[1, 2, 3]);
                            Err(CdrLengthError { length: 1 << 40 })
                        });
                        assert!(matches!(failed, Err(BagError::CdrLength(_))));
                    }
                    bag.write_cdr_with(topic, u64::from(k) * 7, |buf| {
                        buf.extend_from_slice(&data);
                        Ok::<(), CdrLengthError>(())
                    })
                    .unwrap();
                } else {
                    bag.write_cdr(topic, u64::from(k) * 7, &data).unwrap();
                }
            }
            let summary = bag.finish().unwrap();
            assert_eq!(summary.message_count, 300);
            (
                std::fs::read(&summary.mcap_path).unwrap(),
                summary.files[0].crc32,
            )
        };
        let (handed, handed_crc) = write("handed", false);
        let (in_place, in_place_crc) = write("in_place", true);
        assert!(handed.len() > 2 << 20);
        assert!(handed == in_place, "the bags differ");
        // What a reader finds: every payload, in order, and none of the failed ones.
        let read: Vec<(u32, u64, Vec<u8>)> = mcap::MessageStream::new(&in_place)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (m.sequence, m.log_time, m.data.into_owned())
            })
            .collect();
        assert_eq!(read.len(), 300);
        for (k, (sequence, log_time, data)) in (0_u32..).zip(&read) {
            assert_eq!(*sequence, k);
            assert_eq!(*log_time, u64::from(k) * 7);
            assert!(*data == payload(k), "message {k}");
        }
        assert_eq!(handed_crc, crc32fast::hash(&handed));
        assert_eq!(in_place_crc, handed_crc);
    }

    #[test]
    fn the_summary_has_each_files_size_and_crc_on_disk() {
        #[derive(Serialize)]
        struct Block {
            data: Vec<f64>,
        }
        let dir = tempfile::tempdir().unwrap();
        let mut bag = BagWriter::create(&dir.path().join("b"), &BagOptions::new("test")).unwrap();
        let topic = bag
            .add_topic(&TopicSpec {
                name: "/b",
                type_name: "test_msgs/msg/Block",
                schema: "float64[] data\n",
                qos: OfferedQos::reliable(1),
            })
            .unwrap();
        // Messages small and large, over several chunks (1 MiB each).
        for k in 0..400_u32 {
            let n = if k.is_multiple_of(3) {
                10
            } else {
                4000 + k as usize
            };
            let msg = Block {
                data: (0..n).map(|i| f64::from(i as u32 ^ k)).collect(),
            };
            bag.write(topic, u64::from(k) * 1000, &msg).unwrap();
        }
        let summary = bag.finish().unwrap();
        assert!(summary.files[0].bytes > 3 << 20);
        for f in &summary.files {
            let on_disk = std::fs::read(&f.path).unwrap();
            assert_eq!(f.bytes, on_disk.len() as u64, "{}", f.path.display());
            assert_eq!(f.crc32, crc32fast::hash(&on_disk), "{}", f.path.display());
        }
        let bytes = std::fs::read(&summary.mcap_path).unwrap();
        let read = mcap::MessageStream::new(&bytes).unwrap().count();
        assert_eq!(read, 400);
    }
}
