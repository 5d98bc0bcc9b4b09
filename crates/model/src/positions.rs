//! The support positions of the rig: the one table ([`POSITIONS`]) that
//! names each place where a shaft is held to ground, with its rotor, its
//! place on the shaft, and the noise streams of the sensors on its bearing
//! housing. A rig file's `supports` and `dampers` sections list the
//! positions it has (by name, any subset of the table, at most
//! [`MAX_SUPPORTS`]); everything per support (the model's springs and
//! dampers, the plant's switches, the channels, the messages' arrays, the
//! node's parameters, diagnostics and the CLI's `--sfd` names) derives from
//! that list, in table order.
//!
//! Adding a position is a row here (its name, rotor, axial place, the next
//! unused stream slot) and its sections in a preset (ARCHITECTURE.md,
//! "Adding a support position").

use std::fmt;
use std::ops::{Deref, DerefMut};

use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::config::Geometry;
use crate::rig::Rotor;

/// Most support positions a rig may have (the bound of every per-support
/// array, of `RigState`'s and `SfdEnable`'s arrays and of the noise
/// streams' numbering).
pub const MAX_SUPPORTS: usize = 6;

/// The noise streams (of `sensors.seed`) of the sensors on a position's
/// housing, x then y: [`PositionStreams::slot`] of the row's own slot
/// number, so that adding, removing or moving a row renumbers no other
/// channel's stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PositionStreams {
    /// The displacement probe pair at the support point.
    pub probe: [u64; 2],
    /// The housing accelerometer pair.
    pub accelerometer: [u64; 2],
    /// The flow-noise streams of the signal environment (`realism: lab |
    /// engine`) at the housing accelerometers.
    pub flow: [u64; 2],
    /// The keys of the environment's seeded constants (transfer-path
    /// scatter, tone and hum phases) of the housing accelerometers; key 6
    /// is the constants shared by all channels, so no row uses it.
    pub environment: [u64; 2],
}

/// The first four slots' streams, numbered before the rule of
/// [`PositionStreams::slot`] (every recorded bag has them): the three
/// supports of the presets interleaved, `hp_rear` at the next free numbers.
const NUMBERED_SLOTS: [PositionStreams; 4] = [
    PositionStreams::pairs(4, 10, 64, 0),
    PositionStreams::pairs(6, 12, 66, 2),
    PositionStreams::pairs(8, 14, 68, 4),
    PositionStreams::pairs(16, 18, 72, 7),
];

/// Slots from [`NUMBERED_SLOTS`]'s end on take a block of
/// [`STREAMS_PER_SLOT`] streams each from here (past every stream numbered
/// before: disc probes 0–3, keyphasors 20 and 21, the slots' 4–19 and
/// 64–73), and their environment keys two by two from
/// [`FIRST_FREE_ENVIRONMENT_KEY`] (key 6 is the constants shared by all
/// channels).
const FIRST_FREE_STREAM: u64 = 100;
const STREAMS_PER_SLOT: u64 = 6;
const FIRST_FREE_ENVIRONMENT_KEY: u64 = 9;

/// Most slots: the streams stay below the environment's unplaced channels'
/// (2000 on) and its keys below its own-phase keys (1000 on).
pub const MAX_SLOTS: u8 = 64;

impl PositionStreams {
    /// The x/y pairs starting at these streams and environment key.
    const fn pairs(probe: u64, accelerometer: u64, flow: u64, environment: u64) -> Self {
        Self {
            probe: [probe, probe + 1],
            accelerometer: [accelerometer, accelerometer + 1],
            flow: [flow, flow + 1],
            environment: [environment, environment + 1],
        }
    }

    /// The streams of stream slot `slot` (a row's own number, unique in
    /// the table, below [`MAX_SLOTS`]; a const table checks the bound at
    /// compile time): slots 0–3 keep their numbers of before the rule
    /// (bags stay byte-identical), later slots a block each.
    pub const fn slot(slot: u8) -> Self {
        assert!(slot < MAX_SLOTS, "a stream slot at or past MAX_SLOTS");
        let s = slot as usize;
        if s < NUMBERED_SLOTS.len() {
            return NUMBERED_SLOTS[s];
        }
        let n = (s - NUMBERED_SLOTS.len()) as u64;
        let base = FIRST_FREE_STREAM + STREAMS_PER_SLOT * n;
        Self::pairs(base, base + 2, base + 4, FIRST_FREE_ENVIRONMENT_KEY + 2 * n)
    }
}

/// One row of the position table.
#[derive(Debug, Clone, Copy)]
pub struct SupportPosition {
    /// The name: the key of its `supports` and `dampers` sections, of its
    /// parameters (`dampers.NAME.enabled`) and the prefix of its channels
    /// (`NAME_x`); `-` for `_` on the command line (`--sfd lp-front`).
    pub name: &'static str,
    /// The rotor it holds.
    pub rotor: Rotor,
    /// Its signed axial position from its rotor's disc centre, from the
    /// rig file's geometry (PHYSICS.md §1); `None`: the support's own
    /// `axial` key gives it.
    pub axial_from_geometry: Option<fn(&Geometry) -> f64>,
    /// Its sensors' noise streams: `PositionStreams::slot(N)`, N the row's
    /// own stream slot (a new row takes the next unused one; a slot is
    /// never reused nor changed, or the bags recorded with it change).
    pub streams: PositionStreams,
    /// What the docs call it.
    pub description: &'static str,
}

/// Rows are the same row when their names are (names are unique).
impl PartialEq for SupportPosition {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl SupportPosition {
    /// Its name on the command line (`lp-front`).
    pub fn cli_name(&self) -> String {
        self.name.replace('_', "-")
    }
}

/// Every support position a rig file may use, in support order. The disc
/// probes take noise streams 0–3, the environment's shared streams 70 and
/// 71, the keyphasors 20 and 21; the streams of a row derive from its
/// stream slot alone, so a row may be added anywhere.
pub const POSITIONS: [SupportPosition; 4] = [
    SupportPosition {
        name: "lp_front",
        rotor: Rotor::Lp,
        axial_from_geometry: Some(|g| g.l1),
        streams: PositionStreams::slot(0),
        description: "support 1, LP front",
    },
    SupportPosition {
        name: "lp_rear",
        rotor: Rotor::Lp,
        axial_from_geometry: Some(|g| -g.l2),
        streams: PositionStreams::slot(1),
        description: "support 2, LP rear",
    },
    SupportPosition {
        name: "hp_front",
        rotor: Rotor::Hp,
        axial_from_geometry: Some(|g| g.l3),
        streams: PositionStreams::slot(2),
        description: "support 3, HP front",
    },
    SupportPosition {
        name: "hp_rear",
        rotor: Rotor::Hp,
        axial_from_geometry: None,
        streams: PositionStreams::slot(3),
        description: "an HP rear support (its `axial` in the rig file)",
    },
];

/// The row named `name`.
pub fn position(name: &str) -> Option<&'static SupportPosition> {
    POSITIONS.iter().find(|p| p.name == name)
}

/// The row's place in the table.
fn table_index(p: &SupportPosition) -> usize {
    POSITIONS
        .iter()
        .position(|q| q.name == p.name)
        .unwrap_or(POSITIONS.len())
}

/// Every name of the table, comma separated (for messages).
pub fn position_names() -> String {
    POSITIONS.map(|p| p.name).join(", ")
}

/// One value per support of a rig, in support order: a fixed-capacity
/// array (at most [`MAX_SUPPORTS`]) that is `Copy` when `T` is, so the
/// hot path never allocates. It reads as a slice of its length.
#[derive(Clone, Copy)]
pub struct PerSupport<T> {
    items: [T; MAX_SUPPORTS],
    len: u8,
}

impl<T: Copy + Default> PerSupport<T> {
    /// `len` values `f(0)`, `f(1)` …; `len` is cut to [`MAX_SUPPORTS`]
    /// (a validated configuration never has more).
    pub fn from_fn(len: usize, mut f: impl FnMut(usize) -> T) -> Self {
        let len = len.min(MAX_SUPPORTS);
        let mut items = [T::default(); MAX_SUPPORTS];
        for (i, item) in items.iter_mut().enumerate().take(len) {
            *item = f(i);
        }
        Self {
            items,
            len: len as u8,
        }
    }

    /// `len` copies of `value`.
    pub fn filled(len: usize, value: T) -> Self {
        Self::from_fn(len, |_| value)
    }

    /// The values of `values`, if there are at most [`MAX_SUPPORTS`].
    pub fn from_slice(values: &[T]) -> Option<Self> {
        (values.len() <= MAX_SUPPORTS).then(|| Self::from_fn(values.len(), |i| values[i]))
    }

    /// All [`MAX_SUPPORTS`] slots, those past the length at `T::default()`
    /// (every constructor fills them so; nothing writes them after): a
    /// fixed-size array for loops that want no length.
    pub fn padded(&self) -> &[T; MAX_SUPPORTS] {
        &self.items
    }

    /// Each value through `f`.
    pub fn map<U: Copy + Default>(&self, mut f: impl FnMut(T) -> U) -> PerSupport<U> {
        PerSupport::from_fn(self.len(), |i| f(self.items[i]))
    }
}

impl<T: Copy + Default> Default for PerSupport<T> {
    fn default() -> Self {
        Self::from_fn(0, |_| T::default())
    }
}

impl<T> Deref for PerSupport<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.items[..usize::from(self.len)]
    }
}

impl<T> DerefMut for PerSupport<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.items[..usize::from(self.len)]
    }
}

/// The first [`MAX_SUPPORTS`] items (a validated configuration never
/// has more).
impl<T: Copy + Default> FromIterator<T> for PerSupport<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let mut items = [T::default(); MAX_SUPPORTS];
        let mut len = 0;
        for (slot, item) in items.iter_mut().zip(iter) {
            *slot = item;
            len += 1;
        }
        Self {
            items,
            len: len as u8,
        }
    }
}

impl<'a, T> IntoIterator for &'a PerSupport<T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<T: PartialEq> PartialEq for PerSupport<T> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: fmt::Debug> fmt::Debug for PerSupport<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

/// A section keyed by support position (`supports`, the dampers of
/// `dampers`): the rows of [`POSITIONS`] it names, in table order, each
/// with its value. Reads and writes as a YAML mapping `name: value`;
/// a name that is not in the table is an error.
#[derive(Clone, PartialEq)]
pub struct Positioned<T> {
    entries: Vec<(&'static SupportPosition, T)>,
}

impl<T> Positioned<T> {
    /// The entries `(name, value)`, put in table order; `Err(name)` for a
    /// name not in the table or given twice.
    pub fn new<'n>(entries: impl IntoIterator<Item = (&'n str, T)>) -> Result<Self, String> {
        let mut out: Vec<(&'static SupportPosition, T)> = Vec::new();
        for (name, value) in entries {
            let p = position(name).ok_or_else(|| name.to_string())?;
            if out.iter().any(|(q, _)| q.name == p.name) {
                return Err(name.to_string());
            }
            out.push((p, value));
        }
        out.sort_by_key(|(p, _)| table_index(p));
        Ok(Self { entries: out })
    }

    /// How many positions.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The positions and their values, in support order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static SupportPosition, &T)> {
        self.entries.iter().map(|(p, v)| (*p, v))
    }

    /// The values, in support order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.entries.iter().map(|(_, v)| v)
    }

    /// The values, mutable, in support order.
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut T> {
        self.entries.iter_mut().map(|(_, v)| v)
    }

    /// The positions, in support order.
    pub fn positions(&self) -> impl Iterator<Item = &'static SupportPosition> + '_ {
        self.entries.iter().map(|(p, _)| *p)
    }

    /// The value at the position named `name`.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.entries
            .iter()
            .find(|(p, _)| p.name == name)
            .map(|(_, v)| v)
    }

    /// The value at the position named `name`, mutable.
    pub fn get_mut(&mut self, name: &str) -> Option<&mut T> {
        self.entries
            .iter_mut()
            .find(|(p, _)| p.name == name)
            .map(|(_, v)| v)
    }

    /// The support index (order) of the position named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.entries.iter().position(|(p, _)| p.name == name)
    }
}

/// `section["name"]`: the value at a position the section must have.
///
/// # Panics
/// If the section lacks it (for code and tests that name a position of a
/// preset; input goes through [`Positioned::get`]).
impl<T> std::ops::Index<&str> for Positioned<T> {
    type Output = T;
    fn index(&self, name: &str) -> &T {
        self.get(name)
            .unwrap_or_else(|| panic!("no support position `{name}`"))
    }
}

impl<T> std::ops::IndexMut<&str> for Positioned<T> {
    fn index_mut(&mut self, name: &str) -> &mut T {
        self.get_mut(name)
            .unwrap_or_else(|| panic!("no support position `{name}`"))
    }
}

impl<T: fmt::Debug> fmt::Debug for Positioned<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_map()
            .entries(self.entries.iter().map(|(p, v)| (p.name, v)))
            .finish()
    }
}

impl<T: Serialize> Serialize for Positioned<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.entries.len()))?;
        for (p, v) in &self.entries {
            m.serialize_entry(p.name, v)?;
        }
        m.end()
    }
}

/// Reads a mapping of position names, calling `other` for a key that is
/// not a position (`dampers.wall`); shared by [`Positioned`] and the
/// `dampers` section.
pub(crate) struct PositionedVisitor<T, O> {
    pub(crate) other: O,
    pub(crate) marker: std::marker::PhantomData<T>,
}

/// What [`PositionedVisitor`] does with a key that is not a position.
pub(crate) trait OtherKey<'de> {
    /// Handle `key`, reading its value from `map`; `Ok(false)`: not known.
    fn take<A: MapAccess<'de>>(&mut self, key: &str, map: &mut A) -> Result<bool, A::Error>;
    /// The names accepted besides the positions (for the error).
    fn names(&self) -> &'static str;
}

/// No key but the positions.
pub(crate) struct NoOther;

impl<'de> OtherKey<'de> for NoOther {
    fn take<A: MapAccess<'de>>(&mut self, _: &str, _: &mut A) -> Result<bool, A::Error> {
        Ok(false)
    }
    fn names(&self) -> &'static str {
        ""
    }
}

impl<'de, T: Deserialize<'de>, O: OtherKey<'de>> Visitor<'de> for PositionedVisitor<T, O> {
    type Value = (Positioned<T>, O);

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a mapping of support positions ({})", position_names())
    }

    fn visit_map<A: MapAccess<'de>>(mut self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut entries: Vec<(&'static SupportPosition, T)> = Vec::new();
        while let Some(key) = map.next_key::<String>()? {
            if self.other.take(&key, &mut map)? {
                continue;
            }
            let Some(p) = position(&key) else {
                return Err(de::Error::custom(format!(
                    "unknown support position `{key}` (known: {}{})",
                    position_names(),
                    self.other.names()
                )));
            };
            if entries.iter().any(|(q, _)| q.name == p.name) {
                return Err(de::Error::custom(format!("support position `{key}` twice")));
            }
            if entries.len() == MAX_SUPPORTS {
                return Err(de::Error::custom(format!(
                    "more than {MAX_SUPPORTS} support positions"
                )));
            }
            entries.push((p, map.next_value::<T>()?));
        }
        entries.sort_by_key(|(p, _)| table_index(p));
        Ok((Positioned { entries }, self.other))
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Positioned<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (p, _) = d.deserialize_map(PositionedVisitor {
            other: NoOther,
            marker: std::marker::PhantomData,
        })?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_streams_are_unique() {
        for (i, a) in POSITIONS.iter().enumerate() {
            for b in &POSITIONS[i + 1..] {
                assert_ne!(a.name, b.name);
            }
        }
        let mut streams: Vec<u64> = vec![0, 1, 2, 3, 20, 21, 70, 71];
        let mut keys = vec![6];
        for p in &POSITIONS {
            streams.extend(p.streams.probe);
            streams.extend(p.streams.accelerometer);
            streams.extend(p.streams.flow);
            keys.extend(p.streams.environment);
        }
        let mut sorted_keys = keys.clone();
        sorted_keys.sort_unstable();
        sorted_keys.dedup();
        assert_eq!(sorted_keys.len(), keys.len(), "an environment key twice");
        let mut sorted = streams.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), streams.len(), "a noise stream twice");
    }

    /// The streams every recorded bag has (docs/ROS.md, "Sensors"): the
    /// presets' three supports interleaved, `hp_rear` at 16–19 (the
    /// four-support bags), each environment key pair its own.
    #[test]
    fn the_numbered_rows_keep_their_streams() {
        let streams = |name: &str| position(name).unwrap().streams;
        let expect = |probe, accelerometer, flow, environment| PositionStreams {
            probe,
            accelerometer,
            flow,
            environment,
        };
        assert_eq!(
            streams("lp_front"),
            expect([4, 5], [10, 11], [64, 65], [0, 1])
        );
        assert_eq!(
            streams("lp_rear"),
            expect([6, 7], [12, 13], [66, 67], [2, 3])
        );
        assert_eq!(
            streams("hp_front"),
            expect([8, 9], [14, 15], [68, 69], [4, 5])
        );
        assert_eq!(
            streams("hp_rear"),
            expect([16, 17], [18, 19], [72, 73], [7, 8])
        );
    }

    /// Every slot a row may take draws streams and keys of its own, none
    /// of the disc probes', keyphasors' or the environment's shared ones.
    #[test]
    fn every_slot_has_streams_of_its_own() {
        let mut streams: Vec<u64> = vec![0, 1, 2, 3, 20, 21, 70, 71];
        let mut keys = vec![6];
        for slot in 0..MAX_SLOTS {
            let p = PositionStreams::slot(slot);
            streams.extend(p.probe.iter().chain(&p.accelerometer).chain(&p.flow));
            keys.extend(p.environment);
        }
        let n = (streams.len(), keys.len());
        streams.sort_unstable();
        streams.dedup();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!((streams.len(), keys.len()), n, "a stream or key twice");
        assert!(
            *streams.last().unwrap() < 2000,
            "into the unplaced channels' streams"
        );
        assert!(*keys.last().unwrap() < 1000, "into the own-phase keys");
    }

    #[test]
    fn a_section_reads_in_table_order_and_refuses_unknown_names() {
        let s: Positioned<f64> = serde_yaml::from_str("hp_front: 3.0\nlp_front: 1.0\n").unwrap();
        assert_eq!(
            s.positions().map(|p| p.name).collect::<Vec<_>>(),
            ["lp_front", "hp_front"]
        );
        assert_eq!(s.values().copied().collect::<Vec<_>>(), [1.0, 3.0]);
        assert_eq!(s["hp_front"], 3.0);
        assert_eq!(s.index_of("hp_front"), Some(1));
        let e = serde_yaml::from_str::<Positioned<f64>>("middle: 1.0\n").unwrap_err();
        assert!(
            e.to_string().contains("unknown support position `middle`"),
            "{e}"
        );
        let back = serde_yaml::to_string(&s).unwrap();
        assert_eq!(back, "lp_front: 1.0\nhp_front: 3.0\n");
    }

    #[test]
    fn per_support_reads_as_a_slice_of_its_length() {
        let a = PerSupport::from_fn(3, |i| i as f64);
        assert_eq!(&*a, &[0.0, 1.0, 2.0]);
        assert_eq!(a.map(|x| x > 0.5).iter().filter(|&&b| b).count(), 2);
        assert_eq!(PerSupport::<bool>::from_slice(&[true; 7]), None);
        assert_ne!(PerSupport::filled(2, 0.0), PerSupport::filled(3, 0.0));
        let capped: PerSupport<usize> = (0..10).collect();
        assert_eq!(&*capped, &[0, 1, 2, 3, 4, 5][..MAX_SUPPORTS]);
    }
}
