//! The channel table: the one place where the rig's sensor channels are
//! listed. Every channel's name, quantity (hence unit and frame), location,
//! axis, data index within its set and noise stream derive from
//! [`CHANNELS`]; nothing else in the crate spells a channel name.
//!
//! | set | data order | unit | frame |
//! |-----|------------|------|-------|
//! | [`Quantity::Displacement`] | `lp_disc_x`, `lp_disc_y`, `hp_disc_x`, `hp_disc_y`, `lp_front_x`, `lp_front_y`, `lp_rear_x`, `lp_rear_y`, `hp_front_x`, `hp_front_y` | m | `displacement_probes` |
//! | [`Quantity::Acceleration`] | `lp_front_x`, `lp_front_y`, `lp_rear_x`, `lp_rear_y`, `hp_front_x`, `hp_front_y` | m/s^2 | `housing_accelerometers` |
//!
//! The noise stream of a channel (of `sensors.seed`) is its row in the
//! table: the displacement channels 0 … 9 in data order, the acceleration
//! channels 10 … 15.

use rotor_model::{coord, Rig, State, DOF};

/// What the channels of a set measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Displacement probes: both discs' centres and the three support
    /// points, x and y, m.
    Displacement,
    /// Accelerometers on the three bearing housings (support points), x
    /// and y, m/s², from the equations of motion.
    Acceleration,
}

/// The disc a disc probe looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Disc {
    /// The low-pressure rotor's disc (coordinates x1, y1).
    Lp,
    /// The high-pressure rotor's disc (coordinates x2, y2).
    Hp,
}

impl Disc {
    /// 0 for LP, 1 for HP.
    pub const fn index(self) -> usize {
        match self {
            Disc::Lp => 0,
            Disc::Hp => 1,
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
    /// At support point `n` of the rig (`Rig::supports[n]`: 0 LP front,
    /// 1 LP rear, 2 HP front), on its bearing housing.
    Support(usize),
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
    /// 0 for x, 1 for y.
    pub const fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
        }
    }
}

/// One row of the channel table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelSpec {
    /// Name, `<place>_<axis>` (e.g. `lp_front_x`); unique within its set.
    pub name: &'static str,
    /// The set it belongs to.
    pub quantity: Quantity,
    /// Where the sensor sits.
    pub location: Location,
    /// The axis it reads along.
    pub axis: Axis,
    /// Its position in its set's data (the channel index of a block).
    pub data_index: usize,
    /// Its noise stream of `sensors.seed`: its row in [`CHANNELS`].
    pub noise_stream: u64,
}

impl ChannelSpec {
    /// The physical value the channel reads: from the coordinates of
    /// `state` for a displacement, from the accelerations `accel` (q̈) for
    /// an acceleration; a support channel through `rig`'s shaft point.
    #[inline]
    pub fn read(&self, rig: &Rig, state: &State, accel: &[f64; DOF]) -> f64 {
        let source: &[f64] = match self.quantity {
            Quantity::Displacement => &state[..DOF],
            Quantity::Acceleration => accel,
        };
        let (x, y) = match self.location {
            Location::Disc(disc) => {
                let i = disc.x_coordinate();
                (source[i], source[i + 1])
            }
            Location::Support(n) => rig.supports[n].point.of(source),
        };
        match self.axis {
            Axis::X => x,
            Axis::Y => y,
        }
    }
}

/// A row with its place name and axis letter joined into the name; data
/// index and noise stream are filled in by [`number`].
macro_rules! row {
    ($quantity:ident, $place:literal, $location:expr, $axis:ident, $letter:literal) => {
        ChannelSpec {
            name: concat!($place, "_", $letter),
            quantity: Quantity::$quantity,
            location: $location,
            axis: Axis::$axis,
            data_index: 0,
            noise_stream: 0,
        }
    };
}

/// An x and a y row per sensor position.
macro_rules! table {
    ($($quantity:ident $place:literal $location:expr;)*) => {
        [$(
            row!($quantity, $place, $location, X, "x"),
            row!($quantity, $place, $location, Y, "y"),
        )*]
    };
}

/// Fill in every row's data index (its position among the rows of its
/// set) and noise stream (its row).
const fn number<const N: usize>(mut rows: [ChannelSpec; N]) -> [ChannelSpec; N] {
    let mut row = 0;
    while row < N {
        let mut before = 0;
        let mut other = 0;
        while other < row {
            if same_quantity(rows[other].quantity, rows[row].quantity) {
                before += 1;
            }
            other += 1;
        }
        rows[row].data_index = before;
        rows[row].noise_stream = row as u64;
        row += 1;
    }
    rows
}

const fn same_quantity(a: Quantity, b: Quantity) -> bool {
    matches!(
        (a, b),
        (Quantity::Displacement, Quantity::Displacement)
            | (Quantity::Acceleration, Quantity::Acceleration)
    )
}

/// Every channel of the rig, set by set, each set in data order.
pub const CHANNELS: [ChannelSpec; 16] = number(table! {
    Displacement "lp_disc" Location::Disc(Disc::Lp);
    Displacement "hp_disc" Location::Disc(Disc::Hp);
    Displacement "lp_front" Location::Support(0);
    Displacement "lp_rear" Location::Support(1);
    Displacement "hp_front" Location::Support(2);
    Acceleration "lp_front" Location::Support(0);
    Acceleration "lp_rear" Location::Support(1);
    Acceleration "hp_front" Location::Support(2);
});

const fn count(quantity: Quantity) -> usize {
    let mut n = 0;
    let mut row = 0;
    while row < CHANNELS.len() {
        if same_quantity(CHANNELS[row].quantity, quantity) {
            n += 1;
        }
        row += 1;
    }
    n
}

/// The names of a set's `N` channels, in data order.
const fn names<const N: usize>(quantity: Quantity) -> [&'static str; N] {
    let mut out = [""; N];
    let mut row = 0;
    while row < CHANNELS.len() {
        if same_quantity(CHANNELS[row].quantity, quantity) {
            out[CHANNELS[row].data_index] = CHANNELS[row].name;
        }
        row += 1;
    }
    out
}

const DISPLACEMENT_COUNT: usize = count(Quantity::Displacement);
const ACCELERATION_COUNT: usize = count(Quantity::Acceleration);

/// The table, as a static reference.
const ROWS: &[ChannelSpec] = &CHANNELS;
/// The displacement set's rows (the table's first rows).
const DISPLACEMENT_ROWS: &[ChannelSpec] = ROWS.split_at(DISPLACEMENT_COUNT).0;
/// The acceleration set's rows (the table's last rows).
const ACCELERATION_ROWS: &[ChannelSpec] = ROWS.split_at(DISPLACEMENT_COUNT).1;

/// Channel names of the displacement set, in data order.
pub const DISPLACEMENT_CHANNELS: [&str; DISPLACEMENT_COUNT] = names(Quantity::Displacement);

/// Channel names of the acceleration set, in data order.
pub const ACCELERATION_CHANNELS: [&str; ACCELERATION_COUNT] = names(Quantity::Acceleration);

/// Most channels in any set.
pub const MAX_CHANNELS: usize = if DISPLACEMENT_COUNT > ACCELERATION_COUNT {
    DISPLACEMENT_COUNT
} else {
    ACCELERATION_COUNT
};

// The table lists each set's rows together, the displacement set first.
const _: () = assert!(DISPLACEMENT_ROWS.len() + ACCELERATION_ROWS.len() == CHANNELS.len());
const _: () = {
    let mut row = 0;
    while row < CHANNELS.len() {
        let displacement = row < DISPLACEMENT_COUNT;
        assert!(displacement == same_quantity(CHANNELS[row].quantity, Quantity::Displacement));
        row += 1;
    }
};

impl Quantity {
    /// Both sets, in the order of the table.
    pub const ALL: [Quantity; 2] = [Quantity::Displacement, Quantity::Acceleration];

    /// The set's rows of [`CHANNELS`], in data order.
    pub const fn channels(self) -> &'static [ChannelSpec] {
        match self {
            Quantity::Displacement => DISPLACEMENT_ROWS,
            Quantity::Acceleration => ACCELERATION_ROWS,
        }
    }

    /// Number of channels of the set.
    pub const fn channel_count(self) -> usize {
        self.channels().len()
    }

    /// The channels' names, in data order.
    pub const fn channel_names(self) -> &'static [&'static str] {
        match self {
            Quantity::Displacement => &DISPLACEMENT_CHANNELS,
            Quantity::Acceleration => &ACCELERATION_CHANNELS,
        }
    }

    /// The channel named `name`, if the set has it.
    pub fn channel(self, name: &str) -> Option<&'static ChannelSpec> {
        self.channels().iter().find(|c| c.name == name)
    }

    /// The channel at `location` along `axis`, if the set has one there.
    pub fn channel_at(self, location: Location, axis: Axis) -> Option<&'static ChannelSpec> {
        self.channels()
            .iter()
            .find(|c| c.location == location && c.axis == axis)
    }

    /// The SI unit shared by the channels.
    pub const fn unit(self) -> &'static str {
        match self {
            Quantity::Displacement => "m",
            Quantity::Acceleration => "m/s^2",
        }
    }

    /// The frame of the sensor set (the `frame_id` of its messages).
    pub const fn frame_id(self) -> &'static str {
        match self {
            Quantity::Displacement => "displacement_probes",
            Quantity::Acceleration => "housing_accelerometers",
        }
    }

    /// The physical values of the set's channels ([`ChannelSpec::read`]),
    /// written to `out` in data order (`out` holds at least
    /// [`Self::channel_count`] values).
    #[inline]
    pub fn physical_values(self, rig: &Rig, state: &State, accel: &[f64; DOF], out: &mut [f64]) {
        for (value, channel) in out.iter_mut().zip(self.channels()) {
            *value = channel.read(rig, state, accel);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_layout() {
        assert_eq!(
            DISPLACEMENT_CHANNELS,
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
            ACCELERATION_CHANNELS,
            [
                "lp_front_x",
                "lp_front_y",
                "lp_rear_x",
                "lp_rear_y",
                "hp_front_x",
                "hp_front_y",
            ]
        );
        assert_eq!(MAX_CHANNELS, 10);
        assert_eq!(Quantity::Displacement.unit(), "m");
        assert_eq!(Quantity::Acceleration.unit(), "m/s^2");
        assert_eq!(Quantity::Displacement.frame_id(), "displacement_probes");
        assert_eq!(Quantity::Acceleration.frame_id(), "housing_accelerometers");
    }

    #[test]
    fn indices_and_streams_derive_from_the_rows() {
        for q in Quantity::ALL {
            for (i, c) in q.channels().iter().enumerate() {
                assert_eq!(c.quantity, q);
                assert_eq!(c.data_index, i);
                assert_eq!(q.channel(c.name), Some(c));
                assert_eq!(q.channel_at(c.location, c.axis), Some(c));
            }
        }
        let streams: Vec<u64> = CHANNELS.iter().map(|c| c.noise_stream).collect();
        assert_eq!(streams, (0..16).collect::<Vec<u64>>());
        assert_eq!(
            Quantity::Acceleration
                .channel_at(Location::Support(1), Axis::Y)
                .map(|c| (c.name, c.data_index, c.noise_stream)),
            Some(("lp_rear_y", 3, 13))
        );
    }
}
