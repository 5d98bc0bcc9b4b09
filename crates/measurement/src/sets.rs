//! The sensor-set table: one row per set the rig publishes, with its name
//! (which is also its topic's name), frame, unit, how its channels derive
//! from the rig's supports, how it reads an observation and which chain
//! `sensors:` builds for it. The acquisition, the offline bank, the topic
//! table (`rotor_session::interface::Topic::ALL`), the node, the recorder
//! and campaigns all iterate [`SensorSet::ALL`]; a set is added here and
//! nowhere else.

use std::fmt;
use std::hash::{Hash, Hasher};

use crate::channels::{
    acceleration_channels, displacement_channels, keyphasor_channels, ChannelSpec, Disc, Picks, Tap,
};
use crate::config::SensorsConfig;
use crate::grid::SampleGrid;
use crate::sensors::SensorChain;
use rotor_model::config::RigConfig;
use rotor_model::positions::SupportPosition;
use rotor_model::sim::Observation;
use rotor_model::DOF;

/// One row of the set table.
#[derive(Clone, Copy)]
pub struct SensorSet {
    /// The name: its topic's (`displacement`), unique.
    pub name: &'static str,
    /// The `frame_id` of its messages.
    pub frame_id: &'static str,
    /// The SI unit shared by its channels (`1`: dimensionless).
    pub unit: &'static str,
    /// What it measures (for docs and descriptions).
    pub description: &'static str,
    /// Its channels on a rig with these supports (in support order), in
    /// data order.
    pub channels: fn(&[&'static SupportPosition]) -> Vec<ChannelSpec>,
    /// The physical values of its channels (their [`Tap`]s, in data
    /// order, and the same resolved on the rig's supports) at an instant,
    /// in data order (`out` holds at least as many values as channels).
    pub read: fn(&[Tap], &Picks, &Observation, &mut [f64]),
    /// The chain `sensors` configures for its channels on the grid.
    pub chain: fn(&'static SensorSet, Vec<ChannelSpec>, &SensorsConfig, &SampleGrid) -> SensorChain,
}

/// Rows are the same row when their names are (names are unique).
impl PartialEq for SensorSet {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Eq for SensorSet {}

impl Hash for SensorSet {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.name.hash(state);
    }
}

impl fmt::Debug for SensorSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)
    }
}

fn displacement_read(_: &[Tap], picks: &Picks, obs: &Observation, out: &mut [f64]) {
    let Some(q) = obs.state.first_chunk::<DOF>() else {
        unreachable!("a state holds the {DOF} coordinates first")
    };
    picks.read(q, out);
}

fn acceleration_read(_: &[Tap], picks: &Picks, obs: &Observation, out: &mut [f64]) {
    picks.read(&obs.accel, out);
}

/// A keyphasor reads its rotor's angle; its chain makes the pulse of it.
fn keyphasor_read(c: &[Tap], _: &Picks, obs: &Observation, out: &mut [f64]) {
    for (value, tap) in out.iter_mut().zip(c) {
        *value = match tap {
            Tap::Shaft(Disc::Lp) => obs.drive.lp.angle,
            Tap::Shaft(Disc::Hp) => obs.drive.hp.angle,
            // The set's channels are all shafts (keyphasor_channels).
            Tap::Coordinate(_) | Tap::SupportX(_) | Tap::SupportY(_) => f64::NAN,
        };
    }
}

impl SensorSet {
    /// Displacement probes at both discs' centres and at every support,
    /// x and y, m (realistic: the gap).
    pub const DISPLACEMENT: &'static SensorSet = &SensorSet {
        name: "displacement",
        frame_id: "displacement_probes",
        unit: "m",
        description: "displacement probes at both discs and every support, x and y",
        channels: displacement_channels,
        read: displacement_read,
        chain: SensorChain::probes,
    };

    /// Accelerometers on every support's bearing housing, x and y, m/s²,
    /// from the equations of motion.
    pub const ACCELERATION: &'static SensorSet = &SensorSet {
        name: "acceleration",
        frame_id: "housing_accelerometers",
        unit: "m/s^2",
        description: "accelerometers on every support's bearing housing, x and y",
        channels: acceleration_channels,
        read: acceleration_read,
        chain: SensorChain::accelerometers,
    };

    /// A once-per-revolution pulse per rotor (LP, HP), dimensionless
    /// (0 … 1), peaking when the rotor's angle passes 0 mod 2π
    /// ([`crate::sensors::keyphasor`]).
    pub const KEYPHASOR: &'static SensorSet = &SensorSet {
        name: "keyphasor",
        frame_id: "keyphasors",
        unit: "1",
        description: "a once-per-revolution pulse per rotor at shaft angle 0",
        channels: keyphasor_channels,
        read: keyphasor_read,
        chain: SensorChain::keyphasors,
    };

    /// Every set, in the order of their topics and of a tick's blocks.
    pub const ALL: [&'static SensorSet; 3] = [
        SensorSet::DISPLACEMENT,
        SensorSet::ACCELERATION,
        SensorSet::KEYPHASOR,
    ];

    /// Its row in [`Self::ALL`].
    pub fn index(&self) -> usize {
        Self::ALL
            .iter()
            .position(|s| s.name == self.name)
            .unwrap_or(Self::ALL.len())
    }

    /// Its channels on `rig`'s supports.
    pub fn channels_of(&self, rig: &RigConfig) -> Vec<ChannelSpec> {
        let supports: Vec<&'static SupportPosition> = rig.supports.positions().collect();
        (self.channels)(&supports)
    }

    /// The set named `name`.
    pub fn named(name: &str) -> Option<&'static SensorSet> {
        Self::ALL.iter().copied().find(|s| s.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_indices_follow_the_table() {
        for (i, a) in SensorSet::ALL.iter().enumerate() {
            assert_eq!(a.index(), i);
            assert_eq!(SensorSet::named(a.name), Some(*a));
            for b in &SensorSet::ALL[i + 1..] {
                assert_ne!(a.name, b.name);
                assert_ne!(a.frame_id, b.frame_id);
            }
        }
    }

    /// No two channels of a rig with every position draw the same noise
    /// stream, in any set.
    #[test]
    fn streams_are_unique_across_the_sets() {
        let all: Vec<&'static SupportPosition> = rotor_model::positions::POSITIONS.iter().collect();
        let mut streams: Vec<u64> = SensorSet::ALL
            .iter()
            .flat_map(|s| (s.channels)(&all))
            .map(|c| c.noise_stream)
            .collect();
        let n = streams.len();
        streams.sort_unstable();
        streams.dedup();
        assert_eq!(streams.len(), n);
    }
}
