//! A command subscription that a bad message cannot block.
//!
//! RustDDS (0.15, under ros2-client 0.12) drops a DATA submessage whose
//! payload it cannot parse at all (an empty payload, as rclpy's
//! `publish(b"")` sends, or one shorter than the CDR encapsulation header)
//! before it reaches the reader's cache, without marking its sequence
//! number received. A *reliable* reader then waits for that sample for
//! ever, and every later sample of the same publisher stays behind it: the
//! next valid command vanishes (until the writer's history forgets the bad
//! sample, ten messages later with rclpy's default depth).
//!
//! An [`Inbox`] therefore subscribes twice on the same topic, in the same
//! participant: a reliable reader, which keeps the QoS peers match against
//! and requests lost samples again, and a best-effort reader that is the
//! one read. Both feed one cache (RustDDS keeps a cache per topic and
//! participant, de-duplicated by writer and sequence number), so the
//! best-effort reader also gets what the reliable protocol recovered, but
//! it never waits for a sample that will not come.
//!
//! A poll delivers each publisher's samples in its order, never an older
//! one after a newer: a sample older than one already delivered from the
//! same publisher (a late repair) is not delivered but counted in
//! [`Inbound::ReplacedByNewer`], and so are samples that newer ones pushed
//! out of the reader's history ([`READER_DEPTH`]) before a poll took them.
//! What that count means is the caller's: for a topic whose every message
//! is the whole wanted state (a command), the newest wins and the count is
//! what it superseded; for a topic where every message counts, a loss.
//! Nothing valid is reported as unreadable: the reader is drained at every
//! poll, and a poll that takes a full history's worth marks the gaps it
//! finds as overflow.
//!
//! What cannot be read is reported, never dropped silently:
//! - a payload that is not the message type (wrong size or content) comes
//!   through the decoder as a refusal with its reason;
//! - a sample that never arrived readable shows as a gap in its publisher's
//!   sequence numbers that is still open after [`GAP_TIMEOUT`] (longer than
//!   a reliable retransmission takes), or, when it was the publisher's very
//!   first sample, as a sample the reliable reader never confirms. That is
//!   an empty or cut payload, or a sample lost on the way that its
//!   publisher no longer holds (its history is shorter than the loss).
//!
//! Every table is bounded: [`MAX_OPEN_GAPS`] per publisher,
//! [`MAX_PUBLISHERS`] publishers, [`MAX_UNATTRIBUTED`] undecodable samples
//! waiting to be matched with their gaps.

use std::collections::{BTreeMap, VecDeque};
use std::marker::PhantomData;
use std::time::{Duration, Instant};

use ros2_client::{Gid, MessageInfo, Subscription};
use serde::de::{DeserializeOwned, DeserializeSeed, Deserializer};

/// How long a gap in a publisher's sequence numbers may stay open before
/// its samples count as unreadable: longer than a reliable writer takes to
/// repeat a lost sample (Fast DDS heartbeats every 3 s by default).
pub const GAP_TIMEOUT: Duration = Duration::from_secs(5);

/// History depth of the reader that is read: the samples a command topic
/// holds between two polls before newer ones push the oldest out.
/// 0.2 s of a 10 kHz stream; about 250 bytes of cache each.
pub const READER_DEPTH: usize = 2048;

/// Most samples taken from the reader per poll: more than its history
/// holds, so that one poll empties it even while samples keep coming.
const TAKE_PER_POLL: usize = 2 * READER_DEPTH;

/// Most samples read from the confirming reader per poll.
const CONFIRM_PER_POLL: usize = 2 * READER_DEPTH;

/// Most open gaps kept per publisher; beyond, the oldest is reported at
/// once.
pub const MAX_OPEN_GAPS: usize = 1024;

/// Most publishers tracked; beyond, those with no open gap are forgotten.
pub const MAX_PUBLISHERS: usize = 4096;

/// Most undecodable samples kept to be matched with the gaps they leave.
pub const MAX_UNATTRIBUTED: usize = 4096;

/// Most messages from other front ends ([`Inbox::push_cdr`]) waiting for
/// a poll; beyond, the oldest is dropped and reported as replaced by newer.
pub const MAX_FOREIGN: usize = 256;

/// A sample as the decoder left it: the message, or why it is not one.
pub type Checked<M> = Result<M, String>;

/// Decodes `M`, and turns a payload that is not an `M` into an `Err` value
/// instead of a read error, so that the sample keeps its sequence number
/// and publisher (a read error carries neither).
pub struct Lenient<M>(PhantomData<fn() -> M>);

impl<M> Clone for Lenient<M> {
    fn clone(&self) -> Self {
        Self(PhantomData)
    }
}

impl<M> Default for Lenient<M> {
    fn default() -> Self {
        Self(PhantomData)
    }
}

impl<'de, M: DeserializeOwned> DeserializeSeed<'de> for Lenient<M> {
    type Value = Checked<M>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        Ok(M::deserialize(d).map_err(|e| e.to_string()))
    }
}

/// What a poll of an [`Inbox`] found, in arrival order.
#[derive(Debug, Clone, PartialEq)]
pub enum Inbound<M> {
    /// A message.
    Message(M),
    /// Something that came (or should have come) and cannot be used; the
    /// text names the topic and the reason.
    Unreadable(String),
    /// This many readable samples that a newer one replaced before they
    /// could be delivered: older than a sample of the same publisher
    /// already delivered, or pushed out of the reader's history by newer
    /// ones. They are not delivered.
    ReplacedByNewer(u64),
}

/// An open gap: its last missing sequence number, since when, and whether
/// it opened in a poll that found the reader's history full (its samples
/// were then most likely pushed out by newer ones).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Gap {
    end: i64,
    since: Instant,
    overflow: bool,
}

/// What became of a gap that stayed open.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Expired {
    first: i64,
    last: i64,
    overflow: bool,
}

impl Expired {
    fn count(&self) -> u64 {
        u64::try_from(self.last - self.first + 1).unwrap_or(1)
    }
}

/// Where a sample stands among its publisher's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Order {
    /// Newer than any seen before: deliver it.
    Newest,
    /// Older than one seen before (a late repair): the newer one won.
    Late,
}

/// Open gaps of one publisher: first missing → gap.
#[derive(Debug, Default)]
struct Track {
    first: i64,
    first_seen: Option<Instant>,
    last: i64,
    missing: BTreeMap<i64, Gap>,
    confirmed: Option<i64>,
    start_reported: bool,
}

impl Track {
    /// Record sample `sn`; a jump opens a gap (marked `overflow` when the
    /// reader's history was found full).
    fn saw(&mut self, sn: i64, now: Instant, overflow: bool) -> Order {
        if self.first_seen.is_none() {
            self.first = sn;
            self.first_seen = Some(now);
            self.last = sn;
            return Order::Newest;
        }
        if sn > self.last {
            if sn > self.last + 1 {
                self.missing.insert(
                    self.last + 1,
                    Gap {
                        end: sn - 1,
                        since: now,
                        overflow,
                    },
                );
            }
            self.last = sn;
            Order::Newest
        } else {
            self.fill(sn);
            Order::Late
        }
    }

    /// A late sample closes its place in a gap.
    fn fill(&mut self, sn: i64) {
        let Some((&start, &gap)) = self.missing.range(..=sn).next_back() else {
            return;
        };
        if sn > gap.end {
            return;
        }
        self.missing.remove(&start);
        if start < sn {
            self.missing.insert(start, Gap { end: sn - 1, ..gap });
        }
        if sn < gap.end {
            self.missing.insert(sn + 1, gap);
        }
    }

    /// Gaps open for longer than `timeout`, and the oldest beyond
    /// [`MAX_OPEN_GAPS`].
    fn expired(&mut self, now: Instant, timeout: Duration) -> Vec<Expired> {
        let excess = self.missing.len().saturating_sub(MAX_OPEN_GAPS);
        let old: Vec<i64> = self
            .missing
            .iter()
            .enumerate()
            .filter(|(i, (_, g))| *i < excess || now.saturating_duration_since(g.since) >= timeout)
            .map(|(_, (s, _))| *s)
            .collect();
        old.into_iter()
            .filter_map(|first| {
                self.missing.remove(&first).map(|g| Expired {
                    first,
                    last: g.end,
                    overflow: g.overflow,
                })
            })
            .collect()
    }

    /// The publisher's first sample is not its first ever and the reliable
    /// reader, which delivers in order, has confirmed nothing of it after
    /// `timeout`: it waits for an earlier sample that never came readable.
    fn stalled_at_start(&mut self, now: Instant, timeout: Duration) -> bool {
        let due = self
            .first_seen
            .is_some_and(|t| now.saturating_duration_since(t) >= timeout);
        if due && !self.start_reported && self.first > 1 && self.confirmed.is_none() {
            self.start_reported = true;
            return true;
        }
        false
    }
}

/// An inbox as another front end than DDS sees it, whatever its message
/// type: a client of another protocol hands its messages here.
pub trait ForeignInbox {
    /// The topic's name.
    fn topic(&self) -> &str;
    /// A message of this topic that came by another way than DDS (named
    /// by `source`), as ROS 2 CDR with its encapsulation header: decoded
    /// as a DDS sample is and delivered by the next [`Inbox::poll`], after
    /// that poll's DDS samples, so that it meets the same judgement as a
    /// peer's.
    fn push_cdr(&mut self, source: &str, payload: &[u8]);
    /// A message of another front end that cannot be used (`reason` names
    /// it), reported by the next poll.
    fn push_unreadable(&mut self, reason: String);
}

impl<M: DeserializeOwned + 'static> ForeignInbox for Inbox<M> {
    fn topic(&self) -> &str {
        &self.topic
    }

    fn push_cdr(&mut self, source: &str, payload: &[u8]) {
        let inbound = match crate::bag_read::from_cdr::<M>(payload) {
            Ok(m) => Inbound::Message(m),
            Err(e) => Inbound::Unreadable(format!(
                "{} (from {source}): malformed message refused: {e}",
                self.topic
            )),
        };
        self.push_foreign(inbound);
    }

    fn push_unreadable(&mut self, reason: String) {
        self.push_foreign(Inbound::Unreadable(reason));
    }
}

/// A command topic read through a best-effort reader, with a reliable one
/// beside it (see the module documentation).
pub struct Inbox<M: 'static> {
    topic: String,
    reader: Subscription<Checked<M>>,
    reliable: Subscription<Checked<M>>,
    publishers: BTreeMap<Gid, Track>,
    unattributed: VecDeque<Instant>,
    timeout: Duration,
    /// Messages that came by another way than DDS, for the next poll.
    foreign: VecDeque<Inbound<M>>,
    /// Foreign messages pushed out of [`MAX_FOREIGN`] since the last poll.
    foreign_replaced: u64,
    /// Foreign refusals pushed out of [`MAX_FOREIGN`] since the last poll.
    foreign_lost_refusals: u64,
}

impl<M: DeserializeOwned + 'static> Inbox<M> {
    /// An inbox on `topic` (its name, for messages) from its best-effort
    /// `reader` and its `reliable` twin on the same topic.
    pub fn new(
        topic: impl Into<String>,
        reader: Subscription<Checked<M>>,
        reliable: Subscription<Checked<M>>,
    ) -> Self {
        Self {
            topic: topic.into(),
            reader,
            reliable,
            publishers: BTreeMap::new(),
            unattributed: VecDeque::new(),
            timeout: GAP_TIMEOUT,
            foreign: VecDeque::new(),
            foreign_replaced: 0,
            foreign_lost_refusals: 0,
        }
    }

    /// The topic's name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// The reliable reader (for its matched publisher count).
    pub fn reliable(&self) -> &Subscription<Checked<M>> {
        &self.reliable
    }

    fn push_foreign(&mut self, inbound: Inbound<M>) {
        if self.foreign.len() >= MAX_FOREIGN {
            match self.foreign.pop_front() {
                Some(Inbound::Message(_)) => self.foreign_replaced += 1,
                Some(Inbound::Unreadable(_)) => self.foreign_lost_refusals += 1,
                Some(Inbound::ReplacedByNewer(_)) | None => {}
            }
        }
        self.foreign.push_back(inbound);
    }

    /// Take every sample waiting (each publisher's in its order; one older
    /// than a sample already delivered is counted as replaced by newer),
    /// then report what never arrived readable.
    pub fn poll(&mut self) -> Vec<Inbound<M>> {
        let now = Instant::now();
        let mut taken = Vec::new();
        let mut decode_errors = Vec::new();
        for _ in 0..TAKE_PER_POLL {
            match self.reader.take_seed(Lenient::<M>::default()) {
                Ok(None) => break,
                Ok(Some(sample)) => taken.push(sample),
                // Not even decodable (an unknown representation): no
                // publisher, no sequence number. Its gap will show up
                // later and is then counted here, not twice.
                Err(e) => decode_errors.push(format!("{e:?}")),
            }
        }
        // A full history's worth in one poll: the oldest may have been
        // pushed out by newer ones before this poll came.
        let overflow = taken.len() + decode_errors.len() >= READER_DEPTH;
        let mut out = Vec::with_capacity(taken.len() + decode_errors.len());
        let mut late = 0;
        for (checked, info) in taken {
            let order = self.track(&info, now, overflow);
            match checked {
                Ok(_) if order == Order::Late => late += 1,
                Ok(m) => out.push(Inbound::Message(m)),
                Err(reason) => out.push(Inbound::Unreadable(format!(
                    "{}: malformed message refused: {reason}",
                    self.topic
                ))),
            }
        }
        for e in decode_errors {
            if self.unattributed.len() >= MAX_UNATTRIBUTED {
                self.unattributed.pop_front();
            }
            self.unattributed.push_back(now);
            out.push(Inbound::Unreadable(format!(
                "{}: malformed message refused: {e}",
                self.topic
            )));
        }
        if late > 0 {
            out.push(Inbound::ReplacedByNewer(late));
        }
        self.confirm();
        self.report_missing(now, &mut out);
        out.extend(self.foreign.drain(..));
        if self.foreign_lost_refusals > 0 {
            out.push(Inbound::Unreadable(format!(
                "{}: {} more unreadable message(s) from other front ends (beyond {MAX_FOREIGN} waiting)",
                self.topic,
                std::mem::take(&mut self.foreign_lost_refusals)
            )));
        }
        if self.foreign_replaced > 0 {
            out.push(Inbound::ReplacedByNewer(std::mem::take(
                &mut self.foreign_replaced,
            )));
        }
        out
    }

    /// Note what the reliable reader has delivered (it confirms that a
    /// publisher's first samples were readable).
    fn confirm(&mut self) {
        for _ in 0..CONFIRM_PER_POLL {
            match self.reliable.take_seed(Lenient::<M>::default()) {
                Ok(Some((_, info))) => {
                    let t = self.publishers.entry(info.publisher_gid()).or_default();
                    let sn = info.sequence_number();
                    t.confirmed = Some(t.confirmed.map_or(sn, |c| c.max(sn)));
                }
                // Errors were reported from the reader.
                Ok(None) | Err(_) => break,
            }
        }
    }

    fn track(&mut self, info: &MessageInfo, now: Instant, overflow: bool) -> Order {
        self.publishers
            .entry(info.publisher_gid())
            .or_default()
            .saw(info.sequence_number(), now, overflow)
    }

    fn report_missing(&mut self, now: Instant, out: &mut Vec<Inbound<M>>) {
        let timeout = self.timeout;
        while self
            .unattributed
            .front()
            .is_some_and(|t| now.saturating_duration_since(*t) >= 2 * timeout)
        {
            self.unattributed.pop_front();
        }
        let mut pushed_out = 0;
        for (gid, t) in self.publishers.iter_mut() {
            let mut lost: Vec<(String, u64)> = Vec::new();
            for gap in t.expired(now, timeout) {
                if gap.overflow {
                    pushed_out += gap.count();
                    continue;
                }
                let which = if gap.first == gap.last {
                    format!("sequence number {}", gap.first)
                } else {
                    format!("sequence numbers {}..{}", gap.first, gap.last)
                };
                lost.push((which, gap.count()));
            }
            if t.stalled_at_start(now, timeout) {
                lost.push((format!("before sequence number {}", t.first), 1));
            }
            for (which, n) in lost {
                let absorbed = (n as usize).min(self.unattributed.len());
                self.unattributed.drain(..absorbed);
                let left = n - absorbed as u64;
                for _ in 0..left {
                    out.push(Inbound::Unreadable(format!(
                        "{}: a message from publisher {gid:?} ({which}) never arrived readable \
                         (an empty or cut payload, or lost on the way and no longer held by \
                         its publisher): refused",
                        self.topic
                    )));
                }
            }
        }
        if pushed_out > 0 {
            out.push(Inbound::ReplacedByNewer(pushed_out));
        }
        // Publishers long gone stay at a few bytes each; bound the table.
        if self.publishers.len() > MAX_PUBLISHERS {
            self.publishers.retain(|_, t| !t.missing.is_empty());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gap(end: i64, since: Instant) -> Gap {
        Gap {
            end,
            since,
            overflow: false,
        }
    }

    #[test]
    fn gaps_open_fill_and_expire() {
        let t0 = Instant::now();
        let mut t = Track::default();
        assert_eq!(t.saw(1, t0, false), Order::Newest);
        t.saw(2, t0, false);
        t.saw(6, t0, false); // 3..5 missing
        assert_eq!(t.missing.len(), 1);
        assert_eq!(t.saw(4, t0, false), Order::Late); // 3 and 5 remain
        assert_eq!(t.missing.get(&3), Some(&gap(3, t0)));
        assert_eq!(t.missing.get(&5), Some(&gap(5, t0)));
        assert!(t.expired(t0, Duration::from_secs(1)).is_empty());
        let later = t0 + Duration::from_secs(2);
        let e = |first, last| Expired {
            first,
            last,
            overflow: false,
        };
        assert_eq!(
            t.expired(later, Duration::from_secs(1)),
            vec![e(3, 3), e(5, 5)]
        );
        assert!(t.missing.is_empty());
    }

    #[test]
    fn a_gap_found_in_a_full_poll_stays_marked_when_it_is_split() {
        let t0 = Instant::now();
        let mut t = Track::default();
        t.saw(1, t0, false);
        t.saw(11, t0, true); // 2..10 pushed out of a full history
        t.saw(5, t0, false); // one of them repaired late
        let later = t0 + GAP_TIMEOUT;
        let gaps = t.expired(later, GAP_TIMEOUT);
        assert_eq!(gaps.iter().map(Expired::count).sum::<u64>(), 8);
        assert!(gaps.iter().all(|g| g.overflow), "{gaps:?}");
    }

    #[test]
    fn open_gaps_are_bounded() {
        let t0 = Instant::now();
        let mut t = Track::default();
        // Every other sequence number missing: one gap each.
        for k in 0..(MAX_OPEN_GAPS as i64 + 10) {
            t.saw(2 * k + 1, t0, false);
        }
        assert_eq!(t.missing.len(), MAX_OPEN_GAPS + 9);
        let early = t.expired(t0, GAP_TIMEOUT);
        assert_eq!(early.len(), 9, "the oldest beyond the bound, at once");
        assert_eq!(early[0].first, 2);
        assert_eq!(t.missing.len(), MAX_OPEN_GAPS);
    }

    #[test]
    fn a_bad_first_sample_is_seen_through_the_reliable_reader() {
        let t0 = Instant::now();
        let later = t0 + Duration::from_secs(10);
        let mut t = Track::default();
        t.saw(2, t0, false);
        assert!(!t.stalled_at_start(t0, GAP_TIMEOUT));
        assert!(t.stalled_at_start(later, GAP_TIMEOUT));
        assert!(!t.stalled_at_start(later, GAP_TIMEOUT), "reported once");
        let mut ok = Track::default();
        ok.saw(2, t0, false);
        ok.confirmed = Some(2);
        assert!(!ok.stalled_at_start(later, GAP_TIMEOUT));
        let mut first = Track::default();
        first.saw(1, t0, false);
        assert!(!first.stalled_at_start(later, GAP_TIMEOUT));
    }

    #[test]
    fn a_payload_of_another_type_is_an_error_value_not_a_read_error() {
        #[derive(serde::Deserialize, Debug, PartialEq)]
        struct Two {
            a: f64,
            b: f64,
        }
        let decode = |bytes: &[u8]| {
            let mut de = cdr_encoding::CdrDeserializer::<byteorder::LittleEndian>::new(bytes);
            Lenient::<Two>::default().deserialize(&mut de)
        };
        let v = decode(&[0u8; 8]).unwrap();
        assert!(v.is_err(), "{v:?}");
        assert_eq!(decode(&[0u8; 16]).unwrap(), Ok(Two { a: 0.0, b: 0.0 }));
    }
}
