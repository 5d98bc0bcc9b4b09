//! A ros2-client `Context` that honours the ROS 2 discovery environment
//! variables, which RustDDS itself does not read.
//!
//! * `ROS_DOMAIN_ID` (default 0; 0..=232 so that the RTPS ports fit u16)
//! * `ROS_AUTOMATIC_DISCOVERY_RANGE`: `SUBNET` (default) | `LOCALHOST` |
//!   `OFF` | `SYSTEM_DEFAULT` (= SUBNET)
//! * `ROS_LOCALHOST_ONLY=1` (deprecated in Jazzy): as in rcl, it wins over
//!   `ROS_AUTOMATIC_DISCOVERY_RANGE` and means LOCALHOST; `0` or empty is
//!   off. Anything else is refused: a typo must not silently open the node
//!   to the subnet.

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::{dds::rustdds::DomainParticipantBuilder, Context};

/// How long a new participant waits before it gets any endpoint (the ROS
/// context's and the node's), so that its first SPDP announcement leaves
/// before any SEDP. The patched RustDDS (third_party/rustdds) sends it at
/// once (upstream 0.15.1: 100 ms after the participant starts); the wait is
/// the margin for a start-up on a loaded machine. A peer's announcement that
/// arrives before ours has left makes RustDDS send that peer the endpoints
/// (SEDP) before its own SPDP; measured with benches/fleet.py (8 nodes
/// started at once, a Fast DDS subscriber, a capture of the loopback, 4
/// runs, upstream RustDDS): the 4 nodes that the subscriber never saw in 15 s
/// were all among the 8 whose SEDP came first. What still left rigs unseen
/// at 24 and 32 is fixed in the patched RustDDS (its README). Waiting costs
/// 0.15 s at start.
pub const FIRST_ANNOUNCEMENT_WAIT: std::time::Duration = std::time::Duration::from_millis(150);

/// How far discovery reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiscoveryRange {
    /// No discovery at all: the participant is invisible.
    Off,
    /// This host only.
    Localhost,
    /// The local subnet (RustDDS default).
    Subnet,
}

/// A discovery environment variable that cannot be honoured.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// Not a number.
    #[error("ROS_DOMAIN_ID={0:?} is not an integer")]
    DomainNotInteger(String),
    /// Out of range.
    #[error("ROS_DOMAIN_ID={0} is out of range 0..=232")]
    DomainRange(u32),
    /// ROS_LOCALHOST_ONLY other than 0, 1 or empty.
    #[error("ROS_LOCALHOST_ONLY={0:?} is not 0 or 1")]
    LocalhostOnly(String),
    /// Unknown range.
    #[error(
        "ROS_AUTOMATIC_DISCOVERY_RANGE={0:?} is not one of SUBNET, LOCALHOST, OFF, SYSTEM_DEFAULT"
    )]
    Range(String),
    /// DDS refused.
    #[error("cannot create the DDS participant: {0}")]
    Participant(String),
    /// ros2-client refused.
    #[error("cannot create the ROS context: {0}")]
    Context(String),
}

/// Domain and range from the environment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DiscoveryConfig {
    /// ROS_DOMAIN_ID.
    pub domain_id: u16,
    /// The effective discovery range.
    pub range: DiscoveryRange,
}

impl DiscoveryConfig {
    /// From the process environment.
    pub fn from_env() -> Result<Self, EnvError> {
        Self::from_lookup(|k| std::env::var(k).ok())
    }

    /// Testable core: `get` looks an environment variable up.
    pub fn from_lookup(get: impl Fn(&str) -> Option<String>) -> Result<Self, EnvError> {
        let domain_id = match get("ROS_DOMAIN_ID").map(|s| s.trim().to_string()) {
            None => 0,
            Some(s) if s.is_empty() => 0,
            Some(s) => {
                let d: u32 = s
                    .parse()
                    .map_err(|_| EnvError::DomainNotInteger(s.clone()))?;
                if d > 232 {
                    return Err(EnvError::DomainRange(d));
                }
                d as u16
            }
        };
        let localhost_only = match get("ROS_LOCALHOST_ONLY").map(|s| s.trim().to_string()) {
            None => false,
            Some(s) => match s.as_str() {
                "" | "0" => false,
                "1" => true,
                _ => return Err(EnvError::LocalhostOnly(s)),
            },
        };
        let range =
            match get("ROS_AUTOMATIC_DISCOVERY_RANGE").map(|s| s.trim().to_ascii_uppercase()) {
                None => DiscoveryRange::Subnet,
                Some(s) => match s.as_str() {
                    "" | "SUBNET" | "SYSTEM_DEFAULT" => DiscoveryRange::Subnet,
                    "LOCALHOST" => DiscoveryRange::Localhost,
                    "OFF" => DiscoveryRange::Off,
                    _ => return Err(EnvError::Range(s)),
                },
            };
        let range = if localhost_only {
            DiscoveryRange::Localhost
        } else {
            range
        };
        Ok(DiscoveryConfig { domain_id, range })
    }

    /// Create the DDS participant and wrap it in a ros2-client Context.
    pub fn build_context(&self) -> Result<Context, EnvError> {
        let b = DomainParticipantBuilder::new(self.domain_id);
        let b = match self.range {
            // Multicast SPDP on every multicast-capable interface, plus
            // unicast SPDP to the 127.0.0.1 well-known ports.
            DiscoveryRange::Subnet => b,
            // Only 127.0.0.1 is used and advertised.
            DiscoveryRange::Localhost => b
                .with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)])
                .same_host_loopback(true),
            // No interface at all: the participant announces nothing.
            DiscoveryRange::Off => b
                .with_only_networks(Vec::<IpAddr>::new())
                .same_host_loopback(false),
        };
        let dp = b
            .build()
            .map_err(|e| EnvError::Participant(format!("{e:?}")))?;
        if self.range != DiscoveryRange::Off {
            // No endpoint before the participant has announced itself: see
            // FIRST_ANNOUNCEMENT_WAIT.
            std::thread::sleep(FIRST_ANNOUNCEMENT_WAIT);
        }
        Context::from_domain_participant(dp).map_err(|e| EnvError::Context(format!("{e:?}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(vars: &[(&str, &str)]) -> Result<DiscoveryConfig, EnvError> {
        DiscoveryConfig::from_lookup(|k| {
            vars.iter()
                .find(|(a, _)| *a == k)
                .map(|(_, b)| b.to_string())
        })
    }

    #[test]
    fn env_parsing() {
        let c = cfg(&[]).unwrap();
        assert_eq!((c.domain_id, c.range), (0, DiscoveryRange::Subnet));
        let c = cfg(&[
            ("ROS_DOMAIN_ID", "42"),
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "localhost"),
        ])
        .unwrap();
        assert_eq!((c.domain_id, c.range), (42, DiscoveryRange::Localhost));
        let c = cfg(&[
            ("ROS_LOCALHOST_ONLY", "1"),
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET"),
        ])
        .unwrap();
        assert_eq!(c.range, DiscoveryRange::Localhost);
        let c = cfg(&[
            ("ROS_LOCALHOST_ONLY", "0"),
            ("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF"),
        ])
        .unwrap();
        assert_eq!(c.range, DiscoveryRange::Off);
        assert!(cfg(&[("ROS_DOMAIN_ID", "233")]).is_err());
        assert!(cfg(&[("ROS_DOMAIN_ID", "x")]).is_err());
        assert!(cfg(&[("ROS_AUTOMATIC_DISCOVERY_RANGE", "LAN")]).is_err());
        let e = cfg(&[("ROS_LOCALHOST_ONLY", "2")]).unwrap_err().to_string();
        assert_eq!(e, "ROS_LOCALHOST_ONLY=\"2\" is not 0 or 1");
        assert!(cfg(&[("ROS_LOCALHOST_ONLY", "yes")]).is_err());
        assert_eq!(
            cfg(&[("ROS_LOCALHOST_ONLY", "")]).unwrap().range,
            DiscoveryRange::Subnet
        );
    }
}
