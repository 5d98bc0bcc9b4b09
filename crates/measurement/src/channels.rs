//! The channels of the rig's sensor sets, derived from the support-position
//! table (`rotor_model::positions::POSITIONS`) and the supports a rig has:
//! every channel's name, location, axis, data index within its set and
//! noise stream come from here; nothing else in the crate spells a channel
//! name. Which sets there are, with their units and frames, is the set
//! table ([`crate::sets::SensorSet::ALL`]).
//!
//! | set | data order | unit | frame |
//! |-----|------------|------|-------|
//! | `displacement` | `lp_disc_x`, `lp_disc_y`, `hp_disc_x`, `hp_disc_y`, then `NAME_x`, `NAME_y` of each support in support order | m | `displacement_probes` |
//! | `acceleration` | `NAME_x`, `NAME_y` of each support in support order | m/s^2 | `housing_accelerometers` |
//! | `keyphasor` | `lp_keyphasor`, `hp_keyphasor` | 1 | `keyphasors` |
//!
//! A preset's three supports (`lp_front`, `lp_rear`, `hp_front`) give the
//! ten displacement and six acceleration channels of before.
//!
//! The noise stream of a channel (of `sensors.seed`) is fixed by its
//! place, never by its row: the disc probes 0 … 3, a support's probes and
//! accelerometers the streams of its row of the position table
//! (`SupportPosition::streams`), the keyphasors [`KEYPHASOR_STREAMS`]. A
//! rig with more or fewer supports renumbers no other channel's stream.

use rotor_model::positions::{SupportPosition, MAX_SUPPORTS};
use rotor_model::{coord, Rig, Rotor, State, DOF};

/// The disc a disc probe looks at, and the rotor a keyphasor marks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Disc {
    /// The low-pressure rotor's disc (coordinates x1, y1).
    Lp,
    /// The high-pressure rotor's disc (coordinates x2, y2).
    Hp,
}

impl Disc {
    /// Both, LP first.
    pub const ALL: [Disc; 2] = [Disc::Lp, Disc::Hp];

    /// 0 for LP, 1 for HP.
    pub const fn index(self) -> usize {
        match self {
            Disc::Lp => 0,
            Disc::Hp => 1,
        }
    }

    /// `lp` or `hp`.
    pub const fn name(self) -> &'static str {
        match self {
            Disc::Lp => "lp",
            Disc::Hp => "hp",
        }
    }

    /// Index of the disc's x coordinate in q (y follows it).
    const fn x_coordinate(self) -> usize {
        match self {
            Disc::Lp => coord::X1,
            Disc::Hp => coord::X2,
        }
    }
}

/// Where a sensor sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Location {
    /// At a disc centre.
    Disc(Disc),
    /// At support point `n` of the rig (`Rig::supports[n]`, in support
    /// order), on its bearing housing.
    Support(usize),
    /// Looking at a once-per-revolution mark on a rotor's shaft.
    Shaft(Disc),
}

/// The axis a sensor reads along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
}

impl Axis {
    /// Both, x first.
    pub const ALL: [Axis; 2] = [Axis::X, Axis::Y];

    /// 0 for x, 1 for y.
    pub const fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
        }
    }

    /// `x` or `y`.
    pub const fn letter(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
        }
    }
}

/// One channel of a set.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    /// Name, `<place>_<axis>` (e.g. `lp_front_x`) or `<rotor>_keyphasor`;
    /// unique within its set.
    pub name: String,
    /// Where the sensor sits.
    pub location: Location,
    /// The axis it reads along (`None` for a keyphasor).
    pub axis: Option<Axis>,
    /// The support position of a support channel.
    pub position: Option<&'static SupportPosition>,
    /// Its position in its set's data (the channel index of a block).
    pub data_index: usize,
    /// Its noise stream of `sensors.seed`.
    pub noise_stream: u64,
}

/// Most channels in any set: the displacement set of a rig with
/// [`MAX_SUPPORTS`] supports (four disc probes, two per support).
pub const MAX_CHANNELS: usize = 4 + 2 * MAX_SUPPORTS;

/// The disc probes' noise streams, `[disc][axis]`.
pub const DISC_PROBE_STREAMS: [[u64; 2]; 2] = [[0, 1], [2, 3]];

/// The keyphasors' timing-jitter streams, LP then HP.
pub const KEYPHASOR_STREAMS: [u64; 2] = [20, 21];

impl ChannelSpec {
    /// What the channel reads, resolved from its location and axis once
    /// (the per-step read then walks compact [`Tap`]s, not the specs).
    pub fn tap(&self) -> Tap {
        let y = self.axis == Some(Axis::Y);
        match self.location {
            Location::Disc(disc) => Tap::Coordinate(disc.x_coordinate() + usize::from(y)),
            Location::Support(n) if y => Tap::SupportY(n),
            Location::Support(n) => Tap::SupportX(n),
            Location::Shaft(disc) => Tap::Shaft(disc),
        }
    }
}

/// What one channel reads from a vector of coordinates (or their
/// accelerations): [`ChannelSpec::tap`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tap {
    /// Coordinate `i` itself (a disc probe's axis).
    Coordinate(usize),
    /// Support `n`'s point on its shaft, along x.
    SupportX(usize),
    /// Support `n`'s point on its shaft, along y.
    SupportY(usize),
    /// A rotor's shaft: no point (a keyphasor's set reads the angle).
    Shaft(Disc),
}

impl Tap {
    /// The value of the tap in `source` on `rig` (0 for a shaft).
    #[inline]
    pub fn of(self, rig: &Rig, source: &[f64; DOF]) -> f64 {
        match self {
            Tap::Coordinate(i) => source[i],
            Tap::SupportX(n) => rig.supports()[n].point.of(source).0,
            Tap::SupportY(n) => rig.supports()[n].point.of(source).1,
            Tap::Shaft(_) => 0.0,
        }
    }
}

/// Taps resolved on one rig's support points, for the per-step read:
/// every output is `q[i] + w·q[j]`. A support point's axis has the
/// arithmetic of `ShaftPoint::of` (y with w = −axial: the same bits); a
/// coordinate alone adds −0·(+0) = −0 (x + −0 = x for every x, −0 and NaN
/// included); a shaft reads +0 + −0 = +0 (as [`Tap::of`]).
///
/// The channels come in x, y pairs (a disc's or a support's), whose taps
/// are `q[i], q[i+1]` and `q[j], q[j−1]` (`ShaftPoint::of`: x, y and the
/// tilts θy, θx); the zeros are placed so that a coordinate pair and a
/// shaft pair have that form too. Then a pair is read from its `i`, `j`
/// alone, two lanes at once ([`Self::read`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Picks {
    /// Per output, in data order: `i`, `j` (indices into the coordinates
    /// padded with zeros, [`SLOTS`]) and `w`; the first `len` are used.
    i: [u8; MAX_CHANNELS],
    j: [u8; MAX_CHANNELS],
    w: [f64; MAX_CHANNELS],
    len: usize,
    /// Whether every pair of outputs 2p, 2p + 1 has the x, y form above.
    paired: bool,
}

/// The coordinates and zeros an output reads from: `DOF` … `SLOTS` − 1
/// hold +0 (a power of two, so that masking an index drops the bounds
/// check).
const SLOTS: usize = 2 * DOF;
const _: () = assert!(SLOTS.is_power_of_two() && SLOTS <= 256);

impl Picks {
    /// `taps` (in data order) on `rig`'s supports.
    pub fn resolve(taps: &[Tap], rig: &Rig) -> Self {
        let mut picks = Self::default();
        for (k, tap) in taps.iter().enumerate().take(MAX_CHANNELS) {
            // The rotor's x, y and tilts (ShaftPoint::of reads
            // q[b] + a·q[b+3] and q[b+1] − a·q[b+2]).
            let point = |n: usize| {
                rig.supports().get(n).map(|s| {
                    let b = match s.point.rotor {
                        Rotor::Lp => coord::X1,
                        Rotor::Hp => coord::X2,
                    };
                    (b as u8, s.point.axial)
                })
            };
            // Zeros of an even output at DOF (i), DOF + 1 (j), of an odd
            // one at DOF + 1, DOF: the pair form.
            let odd = (k % 2) as u8;
            let (zi, zj) = (DOF as u8 + odd, DOF as u8 + 1 - odd);
            let (i, j, w) = match *tap {
                Tap::Coordinate(i) if i < DOF => (i as u8, zj, -0.0),
                Tap::SupportX(n) => match point(n) {
                    Some((b, axial)) => (b, b + 3, axial),
                    None => (zi, zj, -0.0),
                },
                Tap::SupportY(n) => match point(n) {
                    Some((b, axial)) => (b + 1, b + 2, -axial),
                    None => (zi, zj, -0.0),
                },
                Tap::Coordinate(_) | Tap::Shaft(_) => (zi, zj, -0.0),
            };
            (picks.i[k], picks.j[k], picks.w[k]) = (i, j, w);
            picks.len = k + 1;
        }
        picks.paired = picks.len % 2 == 0
            && (0..picks.len)
                .step_by(2)
                .all(|k| picks.i[k + 1] == picks.i[k] + 1 && picks.j[k + 1] + 1 == picks.j[k]);
        picks
    }

    /// The values of the taps in `source`, into `out` (in data order; as
    /// many as both have).
    #[inline]
    pub fn read(&self, source: &[f64; DOF], out: &mut [f64]) {
        // Room for a pair read at any masked index (`% SLOTS` + 1).
        let mut slots = [0.0; SLOTS + DOF];
        slots[..DOF].copy_from_slice(source);
        let n = self.len.min(out.len());
        if self.paired && n == self.len {
            // Per pair: (q[i], q[i+1]) + (w, w')·(q[m+1], q[m]), m = j − 1
            // (the odd output's j): the arithmetic of the loop below, lane
            // by lane, in two-lane loads.
            let pairs = out[..n].chunks_exact_mut(2);
            let taps = self.i.chunks_exact(2).zip(self.j.chunks_exact(2));
            for ((o, (i, j)), w) in pairs.zip(taps).zip(self.w.chunks_exact(2)) {
                let (i, m) = (usize::from(i[0]) % SLOTS, usize::from(j[1]) % SLOTS);
                let (a, b) = ([slots[i], slots[i + 1]], [slots[m + 1], slots[m]]);
                o[0] = a[0] + w[0] * b[0];
                o[1] = a[1] + w[1] * b[1];
            }
            return;
        }
        let taps = self.i.iter().zip(&self.j).zip(&self.w);
        for (o, ((&i, &j), &w)) in out[..n].iter_mut().zip(taps) {
            *o = slots[usize::from(i) % SLOTS] + w * slots[usize::from(j) % SLOTS];
        }
    }
}

/// The taps of `channels`, in their order.
pub fn taps(channels: &[ChannelSpec]) -> Vec<Tap> {
    channels.iter().map(ChannelSpec::tap).collect()
}

/// The displacement (from the coordinates of `state`) of each of the
/// channels whose taps are `taps`, in data order, into `out`.
#[inline]
pub fn read_displacements(taps: &[Tap], rig: &Rig, state: &State, out: &mut [f64]) {
    let Some(q) = state.first_chunk::<DOF>() else {
        unreachable!("a state holds the {DOF} coordinates first")
    };
    for (value, tap) in out.iter_mut().zip(taps) {
        *value = tap.of(rig, q);
    }
}

/// The acceleration (from q̈, `accel`) of each of the channels whose taps
/// are `taps`, in data order, into `out`.
#[inline]
pub fn read_accelerations(taps: &[Tap], rig: &Rig, accel: &[f64; DOF], out: &mut [f64]) {
    for (value, tap) in out.iter_mut().zip(taps) {
        *value = tap.of(rig, accel);
    }
}

/// Fill in the data indices (the order given).
fn numbered(mut rows: Vec<ChannelSpec>) -> Vec<ChannelSpec> {
    for (i, row) in rows.iter_mut().enumerate() {
        row.data_index = i;
    }
    rows
}

/// An x and a y channel at `location`, named `place_x`, `place_y`.
fn pair<'a>(
    place: &'a str,
    location: Location,
    position: Option<&'static SupportPosition>,
    streams: [u64; 2],
) -> impl Iterator<Item = ChannelSpec> + 'a {
    Axis::ALL.into_iter().map(move |axis| ChannelSpec {
        name: format!("{place}_{}", axis.letter()),
        location,
        axis: Some(axis),
        position,
        data_index: 0,
        noise_stream: streams[axis.index()],
    })
}

/// The displacement probes of a rig with `supports` (in support order):
/// both discs, then each support, x and y.
pub fn displacement_channels(supports: &[&'static SupportPosition]) -> Vec<ChannelSpec> {
    let discs = Disc::ALL.into_iter().flat_map(|d| {
        pair(
            if d == Disc::Lp { "lp_disc" } else { "hp_disc" },
            Location::Disc(d),
            None,
            DISC_PROBE_STREAMS[d.index()],
        )
    });
    let at_supports = supports
        .iter()
        .enumerate()
        .flat_map(|(n, p)| pair(p.name, Location::Support(n), Some(*p), p.streams.probe));
    numbered(discs.chain(at_supports).collect())
}

/// The housing accelerometers of a rig with `supports`: each support, x
/// and y.
pub fn acceleration_channels(supports: &[&'static SupportPosition]) -> Vec<ChannelSpec> {
    numbered(
        supports
            .iter()
            .enumerate()
            .flat_map(|(n, p)| {
                pair(
                    p.name,
                    Location::Support(n),
                    Some(*p),
                    p.streams.accelerometer,
                )
            })
            .collect(),
    )
}

/// The keyphasors: one per rotor, whatever the supports.
pub fn keyphasor_channels(_supports: &[&'static SupportPosition]) -> Vec<ChannelSpec> {
    numbered(
        Disc::ALL
            .into_iter()
            .map(|d| ChannelSpec {
                name: format!("{}_keyphasor", d.name()),
                location: Location::Shaft(d),
                axis: None,
                position: None,
                data_index: 0,
                noise_stream: KEYPHASOR_STREAMS[d.index()],
            })
            .collect(),
    )
}

/// The channel named `name` among `channels`.
pub fn channel_named<'a>(channels: &'a [ChannelSpec], name: &str) -> Option<&'a ChannelSpec> {
    channels.iter().find(|c| c.name == name)
}

/// The channel at `location` along `axis` among `channels`.
pub fn channel_at(
    channels: &[ChannelSpec],
    location: Location,
    axis: Option<Axis>,
) -> Option<&ChannelSpec> {
    channels
        .iter()
        .find(|c| c.location == location && c.axis == axis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotor_model::positions::{position, POSITIONS};

    fn three() -> Vec<&'static SupportPosition> {
        ["lp_front", "lp_rear", "hp_front"]
            .iter()
            .map(|n| position(n).unwrap())
            .collect()
    }

    fn names(channels: &[ChannelSpec]) -> Vec<&str> {
        channels.iter().map(|c| c.name.as_str()).collect()
    }

    /// The presets' layout and streams, as published before the channels
    /// derived from the position table: displacement 0 … 9 in data order,
    /// acceleration 10 … 15.
    #[test]
    fn three_supports_give_the_published_layout_and_streams() {
        let d = displacement_channels(&three());
        let a = acceleration_channels(&three());
        assert_eq!(
            names(&d),
            [
                "lp_disc_x",
                "lp_disc_y",
                "hp_disc_x",
                "hp_disc_y",
                "lp_front_x",
                "lp_front_y",
                "lp_rear_x",
                "lp_rear_y",
                "hp_front_x",
                "hp_front_y",
            ]
        );
        assert_eq!(
            names(&a),
            [
                "lp_front_x",
                "lp_front_y",
                "lp_rear_x",
                "lp_rear_y",
                "hp_front_x",
                "hp_front_y",
            ]
        );
        let streams: Vec<u64> = d.iter().chain(&a).map(|c| c.noise_stream).collect();
        assert_eq!(streams, (0..16).collect::<Vec<u64>>());
        for (i, c) in d.iter().enumerate() {
            assert_eq!(c.data_index, i);
            assert_eq!(channel_named(&d, &c.name), Some(c));
            assert_eq!(channel_at(&d, c.location, c.axis), Some(c));
        }
        assert_eq!(
            channel_at(&a, Location::Support(1), Some(Axis::Y)).map(|c| (
                c.name.as_str(),
                c.data_index,
                c.noise_stream
            )),
            Some(("lp_rear_y", 3, 13))
        );
    }

    #[test]
    fn a_fourth_support_adds_channels_and_renumbers_no_stream() {
        let four: Vec<&'static SupportPosition> = POSITIONS.iter().collect();
        let (d3, d4) = (
            displacement_channels(&three()),
            displacement_channels(&four),
        );
        let (a3, a4) = (
            acceleration_channels(&three()),
            acceleration_channels(&four),
        );
        assert_eq!(d4.len(), 12);
        assert_eq!(a4.len(), 8);
        assert_eq!(d4[..10], d3[..]);
        assert_eq!(a4[..6], a3[..]);
        assert_eq!(names(&a4[6..]), ["hp_rear_x", "hp_rear_y"]);
        assert_eq!(a4[7].location, Location::Support(3));
        // A rig without lp_rear: hp_front keeps its streams at support 1.
        let two = [position("lp_front").unwrap(), position("hp_front").unwrap()];
        let a2 = acceleration_channels(&two);
        assert_eq!(
            a2.iter()
                .map(|c| (c.name.as_str(), c.noise_stream))
                .collect::<Vec<_>>(),
            [
                ("lp_front_x", 10),
                ("lp_front_y", 11),
                ("hp_front_x", 14),
                ("hp_front_y", 15)
            ]
        );
        assert_eq!(a2[2].location, Location::Support(1));
        assert_eq!(
            displacement_channels(&[&POSITIONS[0]; MAX_SUPPORTS]).len(),
            MAX_CHANNELS
        );
    }

    /// The resolved picks read, bit for bit, what the taps read (`Tap::of`,
    /// the arithmetic of `ShaftPoint::of`), on whole rows and on exact
    /// slices, paired or not, for signed zeros, NaN and infinities too.
    #[test]
    fn picks_read_the_taps_bit_for_bit() {
        let config = rotor_model::config::RigConfig::preset("defect", &[]).unwrap();
        let rig = Rig::new(&config);
        let supports: Vec<&'static SupportPosition> = config.supports.positions().collect();
        let mut tap_sets: Vec<Vec<Tap>> = [displacement_channels, acceleration_channels]
            .iter()
            .map(|f| taps(&f(&supports)))
            .collect();
        tap_sets.push(taps(&keyphasor_channels(&supports)));
        // A missing support, an odd count, a pair out of order.
        tap_sets.push(vec![Tap::SupportX(9), Tap::SupportY(9), Tap::Coordinate(4)]);
        tap_sets.push(vec![Tap::SupportY(0), Tap::SupportX(0)]);
        let specials = [
            -0.0,
            0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -1.5e-3,
        ];
        for (k, set) in tap_sets.iter().enumerate() {
            let picks = Picks::resolve(set, &rig);
            for trial in 0..40 {
                let source: [f64; DOF] = std::array::from_fn(|i| {
                    let v = ((trial * 7 + i * 13) % 17) as f64 * 1e-4 - 8e-4;
                    if (trial + i) % 5 == 0 {
                        specials[(trial + i) % specials.len()]
                    } else {
                        v
                    }
                });
                // A support the rig lacks reads +0 (as a shaft).
                let of = |t: &Tap| match *t {
                    Tap::SupportX(n) | Tap::SupportY(n) if n >= rig.supports().len() => 0.0,
                    t => t.of(&rig, &source),
                };
                let want: Vec<u64> = set.iter().map(|t| of(t).to_bits()).collect();
                let mut row = [0.0; MAX_CHANNELS];
                picks.read(&source, &mut row);
                let mut exact = vec![0.0; set.len()];
                picks.read(&source, &mut exact);
                let row_bits: Vec<u64> = row[..set.len()].iter().map(|v| v.to_bits()).collect();
                let exact_bits: Vec<u64> = exact.iter().map(|v| v.to_bits()).collect();
                assert_eq!(row_bits, want, "set {k}, trial {trial}");
                assert_eq!(exact_bits, want, "set {k}, trial {trial}");
                assert!(row[set.len()..].iter().all(|v| v.to_bits() == 0));
            }
        }
    }
}
