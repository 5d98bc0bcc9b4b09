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
//! What cannot be read is reported, never dropped silently:
//! - a payload that is not the message type (wrong size or content) comes
//!   through the decoder as a refusal with its reason;
//! - a sample that never arrived readable shows as a gap in its publisher's
//!   sequence numbers that is still open after [`GAP_TIMEOUT`] (longer than
//!   a reliable retransmission takes), or, when it was the publisher's very
//!   first sample, as a sample the reliable reader never confirms.

use std::collections::BTreeMap;
use std::marker::PhantomData;
use std::time::{Duration, Instant};

use ros2_client::{Gid, MessageInfo, Subscription};
use serde::de::{DeserializeOwned, DeserializeSeed, Deserializer};

/// How long a gap in a publisher's sequence numbers may stay open before
/// its samples count as unreadable: longer than a reliable writer takes to
/// repeat a lost sample (Fast DDS heartbeats every 3 s by default).
pub const GAP_TIMEOUT: Duration = Duration::from_secs(5);

/// Most samples read from the confirming reader per poll.
const CONFIRM_PER_POLL: usize = 1024;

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
}

/// Open gaps of one publisher: first missing → (last missing, since).
#[derive(Debug, Default)]
struct Track {
    first: i64,
    first_seen: Option<Instant>,
    last: i64,
    missing: BTreeMap<i64, (i64, Instant)>,
    confirmed: Option<i64>,
    start_reported: bool,
}

impl Track {
    /// Record sample `sn`; a jump opens a gap.
    fn saw(&mut self, sn: i64, now: Instant) {
        if self.first_seen.is_none() {
            self.first = sn;
            self.first_seen = Some(now);
            self.last = sn;
            return;
        }
        if sn > self.last {
            if sn > self.last + 1 {
                self.missing.insert(self.last + 1, (sn - 1, now));
            }
            self.last = sn;
        } else {
            self.fill(sn);
        }
    }

    /// A late sample closes its place in a gap.
    fn fill(&mut self, sn: i64) {
        let Some((&start, &(end, since))) = self.missing.range(..=sn).next_back() else {
            return;
        };
        if sn > end {
            return;
        }
        self.missing.remove(&start);
        if start < sn {
            self.missing.insert(start, (sn - 1, since));
        }
        if sn < end {
            self.missing.insert(sn + 1, (end, since));
        }
    }

    /// Gaps open for longer than `timeout`, as (first, last) ranges.
    fn expired(&mut self, now: Instant, timeout: Duration) -> Vec<(i64, i64)> {
        let old: Vec<i64> = self
            .missing
            .iter()
            .filter(|(_, (_, since))| now.saturating_duration_since(*since) >= timeout)
            .map(|(s, _)| *s)
            .collect();
        old.into_iter()
            .filter_map(|s| self.missing.remove(&s).map(|(e, _)| (s, e)))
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

/// A command topic read through a best-effort reader, with a reliable one
/// beside it (see the module documentation).
pub struct Inbox<M: 'static> {
    topic: String,
    reader: Subscription<Checked<M>>,
    reliable: Subscription<Checked<M>>,
    publishers: BTreeMap<Gid, Track>,
    unattributed: Vec<Instant>,
    timeout: Duration,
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
            unattributed: Vec::new(),
            timeout: GAP_TIMEOUT,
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

    /// Take up to `max` samples, then report what never arrived readable.
    pub fn poll(&mut self, max: usize) -> Vec<Inbound<M>> {
        let now = Instant::now();
        let mut out = Vec::new();
        for _ in 0..max {
            match self.reader.take_seed(Lenient::<M>::default()) {
                Ok(None) => break,
                Ok(Some((checked, info))) => {
                    self.track(&info, now);
                    out.push(match checked {
                        Ok(m) => Inbound::Message(m),
                        Err(reason) => Inbound::Unreadable(format!(
                            "{}: malformed message refused: {reason}",
                            self.topic
                        )),
                    });
                }
                Err(e) => {
                    // Not even decodable (an unknown representation): no
                    // publisher, no sequence number. Its gap will show up
                    // later and is then counted here, not twice.
                    self.unattributed.push(now);
                    out.push(Inbound::Unreadable(format!(
                        "{}: malformed message refused: {e:?}",
                        self.topic
                    )));
                }
            }
        }
        for _ in 0..CONFIRM_PER_POLL {
            match self.reliable.take_seed(Lenient::<M>::default()) {
                Ok(Some((_, info))) => {
                    let t = self.publishers.entry(info.publisher_gid()).or_default();
                    let sn = info.sequence_number();
                    t.confirmed = Some(t.confirmed.map_or(sn, |c| c.max(sn)));
                }
                // Errors were reported from the reader above.
                Ok(None) | Err(_) => break,
            }
        }
        self.report_missing(now, &mut out);
        out
    }

    fn track(&mut self, info: &MessageInfo, now: Instant) {
        self.publishers
            .entry(info.publisher_gid())
            .or_default()
            .saw(info.sequence_number(), now);
    }

    fn report_missing(&mut self, now: Instant, out: &mut Vec<Inbound<M>>) {
        let timeout = self.timeout;
        self.unattributed
            .retain(|t| now.saturating_duration_since(*t) < 2 * timeout);
        for (gid, t) in self.publishers.iter_mut() {
            let mut lost: Vec<(String, u64)> = t
                .expired(now, timeout)
                .into_iter()
                .map(|(a, b)| {
                    let n = u64::try_from(b - a + 1).unwrap_or(1);
                    let which = if a == b {
                        format!("sequence number {a}")
                    } else {
                        format!("sequence numbers {a}..{b}")
                    };
                    (which, n)
                })
                .collect();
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
                         (empty or cut payload): refused",
                        self.topic
                    )));
                }
            }
        }
        // Publishers long gone stay at a few bytes each; bound the table.
        if self.publishers.len() > 4096 {
            self.publishers.retain(|_, t| !t.missing.is_empty());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_open_fill_and_expire() {
        let t0 = Instant::now();
        let mut t = Track::default();
        t.saw(1, t0);
        t.saw(2, t0);
        t.saw(6, t0); // 3..5 missing
        assert_eq!(t.missing.len(), 1);
        t.saw(4, t0); // late: 3 and 5 remain
        assert_eq!(t.missing.get(&3), Some(&(3, t0)));
        assert_eq!(t.missing.get(&5), Some(&(5, t0)));
        assert!(t.expired(t0, Duration::from_secs(1)).is_empty());
        let later = t0 + Duration::from_secs(2);
        assert_eq!(
            t.expired(later, Duration::from_secs(1)),
            vec![(3, 3), (5, 5)]
        );
        assert!(t.missing.is_empty());
    }

    #[test]
    fn a_bad_first_sample_is_seen_through_the_reliable_reader() {
        let t0 = Instant::now();
        let later = t0 + Duration::from_secs(10);
        let mut t = Track::default();
        t.saw(2, t0);
        assert!(!t.stalled_at_start(t0, GAP_TIMEOUT));
        assert!(t.stalled_at_start(later, GAP_TIMEOUT));
        assert!(!t.stalled_at_start(later, GAP_TIMEOUT), "reported once");
        let mut ok = Track::default();
        ok.saw(2, t0);
        ok.confirmed = Some(2);
        assert!(!ok.stalled_at_start(later, GAP_TIMEOUT));
        let mut first = Track::default();
        first.saw(1, t0);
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
