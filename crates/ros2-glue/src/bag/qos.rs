//! The QoS a publisher offered, as rosbag2 records it (channel metadata
//! `offered_qos_profiles` and `metadata.yaml`).

/// Reliability of an offered QoS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reliability {
    /// Resent until acknowledged.
    Reliable,
    /// Sent once.
    BestEffort,
}

/// Durability of an offered QoS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Late joiners get nothing sent before.
    Volatile,
    /// Late joiners get the last `depth` messages.
    TransientLocal,
}

/// The QoS a publisher offered, as rosbag2 records it: history keep-last
/// `depth`, `reliability`, `durability`; deadline, lifespan and liveliness
/// lease infinite, liveliness automatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OfferedQos {
    /// History depth (keep last N).
    pub depth: u32,
    /// Reliable or best effort.
    pub reliability: Reliability,
    /// Volatile or transient local.
    pub durability: Durability,
}

impl OfferedQos {
    /// Reliable, volatile, keep last `depth`.
    pub fn reliable(depth: u32) -> Self {
        Self {
            depth,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
        }
    }

    /// Best effort, volatile, keep last `depth`.
    pub fn best_effort(depth: u32) -> Self {
        Self {
            depth,
            reliability: Reliability::BestEffort,
            durability: Durability::Volatile,
        }
    }

    /// rosbag2's YAML of this profile: a list of one profile, each line
    /// after `indent` (no newline at the end). With an empty indent this is
    /// the channel metadata `offered_qos_profiles`.
    pub fn yaml(&self, indent: &str) -> String {
        // rosbag2's "infinite" duration: i64::MAX ns as sec and nsec.
        let never = format!("nsec: 854775807\n{indent}    sec: 9223372036");
        format!(
            "{i}- avoid_ros_namespace_conventions: false\n\
             {i}  deadline:\n{i}    {never}\n\
             {i}  depth: {depth}\n\
             {i}  durability: {durability}\n\
             {i}  history: keep_last\n\
             {i}  lifespan:\n{i}    {never}\n\
             {i}  liveliness: automatic\n\
             {i}  liveliness_lease_duration:\n{i}    {never}\n\
             {i}  reliability: {reliability}",
            i = indent,
            depth = self.depth,
            durability = match self.durability {
                Durability::Volatile => "volatile",
                Durability::TransientLocal => "transient_local",
            },
            reliability = match self.reliability {
                Reliability::Reliable => "reliable",
                Reliability::BestEffort => "best_effort",
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qos_yaml_reads_back_as_rosbag2_profile() {
        let y: serde_yaml::Value =
            serde_yaml::from_str(&OfferedQos::best_effort(10).yaml("")).unwrap();
        let p = &y[0];
        assert_eq!(p["depth"], 10);
        assert_eq!(p["reliability"], "best_effort");
        assert_eq!(p["durability"], "volatile");
        assert_eq!(p["history"], "keep_last");
        assert_eq!(p["deadline"]["sec"], 9_223_372_036_u64);
        assert_eq!(p["deadline"]["nsec"], 854_775_807_u64);
    }
}
