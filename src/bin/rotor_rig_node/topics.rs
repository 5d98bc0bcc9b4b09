//! The node's topics, their types and QoS.
//!
//! | topic (default) | type | QoS |
//! |---|---|---|
//! | `<ns>/displacement` | rotor_rig_msgs/SampleBlock | best effort, keep last 10, volatile |
//! | `<ns>/acceleration` | rotor_rig_msgs/SampleBlock | best effort, keep last 10, volatile |
//! | `<ns>/state` | rotor_rig_msgs/RigState | reliable, keep last 10, volatile |
//! | `/clock` (sim time only) | rosgraph_msgs/Clock | reliable, keep last 1, volatile |
//! | `/diagnostics` | diagnostic_msgs/DiagnosticArray | reliable, keep last 10, volatile |
//! | `<ns>/speed_command` (sub) | rotor_rig_msgs/SpeedCommand | reliable, keep last 10 |
//! | `<ns>/sfd_enable` (sub) | rotor_rig_msgs/SfdEnable | reliable, keep last 10 |
//! | `<ns>/defect_command` (sub) | rotor_rig_msgs/DefectCommand | reliable, keep last 10 |
//!
//! Reliable publishers never stall the simulation loop: when a reader's
//! window is full the message is dropped and counted (diagnostics).

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{CreateError, MessageTypeName, Name, Node, Publisher, QosProfile, Subscription};

use crate::msgs::{
    Clock, DefectCommand, DiagnosticArray, RigState, Ros, SampleBlock, SfdEnable, SpeedCommand,
};
use crate::ros_args::RosArgs;

/// Interface package of the rig's own messages.
pub const PACKAGE: &str = "rotor_rig_msgs";

/// A topic that cannot be created.
#[derive(Debug, thiserror::Error)]
pub enum TopicError {
    /// Not a valid ROS name.
    #[error("topic name `{name}`: {reason}")]
    Name {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// ros2-client refused.
    #[error("topic `{name}`: {source}")]
    Create {
        /// The name.
        name: String,
        /// Why.
        source: CreateError,
    },
}

/// Sensor streams: best effort, keep last 10 (SensorDataQoS subscribers
/// with depth 5 match).
pub fn sensor_qos() -> QosProfile {
    QosProfile::default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Commands, state, diagnostics: reliable, never blocking the loop.
pub fn reliable_qos(depth: usize) -> QosProfile {
    QosProfile::default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// Everything the node publishes.
pub struct Publishers {
    /// Displacement probe blocks.
    pub displacement: Publisher<Ros<SampleBlock>>,
    /// Housing accelerometer blocks.
    pub acceleration: Publisher<Ros<SampleBlock>>,
    /// Rig state.
    pub state: Publisher<Ros<RigState>>,
    /// Simulation clock (only off the wall clock).
    pub clock: Option<Publisher<Ros<Clock>>>,
    /// Diagnostics.
    pub diagnostics: Publisher<Ros<DiagnosticArray>>,
}

/// Everything the node subscribes to.
pub struct Subscriptions {
    /// Speed commands.
    pub speed: Subscription<Ros<SpeedCommand>>,
    /// Damper switches.
    pub sfd: Subscription<Ros<SfdEnable>>,
    /// Defect changes.
    pub defect: Subscription<Ros<DefectCommand>>,
}

/// The resolved topic names, for the start-up log.
#[derive(Debug, Clone, Default)]
pub struct TopicNames {
    /// (role, fully qualified name, type) per topic.
    pub list: Vec<(&'static str, String, String)>,
}

struct Maker<'a> {
    node: &'a mut Node,
    args: &'a RosArgs,
    name: &'a str,
    ns: &'a str,
    names: TopicNames,
}

impl Maker<'_> {
    fn topic(
        &mut self,
        role: &'static str,
        relative: &str,
        pkg: &str,
        ty: &str,
        qos: &QosProfile,
    ) -> Result<ros2_client::dds::rustdds::Topic, TopicError> {
        let full = self.args.resolve_topic(self.name, self.ns, relative);
        let parsed = Name::parse(&full).map_err(|e| TopicError::Name {
            name: full.clone(),
            reason: e.to_string(),
        })?;
        let topic = self
            .node
            .create_topic(&parsed, MessageTypeName::new(pkg, ty), qos)
            .map_err(|source| TopicError::Create {
                name: full.clone(),
                source,
            })?;
        self.names
            .list
            .push((role, full, format!("{pkg}/msg/{ty}")));
        Ok(topic)
    }

    fn publisher<M: serde::Serialize>(
        &mut self,
        role: &'static str,
        relative: &str,
        pkg: &str,
        ty: &str,
        qos: QosProfile,
    ) -> Result<Publisher<M>, TopicError> {
        let t = self.topic(role, relative, pkg, ty, &qos)?;
        self.node
            .create_publisher::<M>(&t, Some(qos))
            .map_err(|source| TopicError::Create {
                name: relative.to_string(),
                source,
            })
    }

    fn subscription<M: 'static>(
        &mut self,
        role: &'static str,
        relative: &str,
        ty: &str,
    ) -> Result<Subscription<M>, TopicError> {
        let qos = reliable_qos(10);
        let t = self.topic(role, relative, PACKAGE, ty, &qos)?;
        self.node
            .create_subscription::<M>(&t, Some(qos))
            .map_err(|source| TopicError::Create {
                name: relative.to_string(),
                source,
            })
    }
}

/// Create the topics of node `name` in namespace `ns`, with `args`' remaps;
/// `/clock` only when `sim_time`.
pub fn create(
    node: &mut Node,
    args: &RosArgs,
    name: &str,
    ns: &str,
    sim_time: bool,
) -> Result<(Publishers, Subscriptions, TopicNames), TopicError> {
    let mut m = Maker {
        node,
        args,
        name,
        ns,
        names: TopicNames::default(),
    };
    let pubs = Publishers {
        displacement: m.publisher("pub", "displacement", PACKAGE, "SampleBlock", sensor_qos())?,
        acceleration: m.publisher("pub", "acceleration", PACKAGE, "SampleBlock", sensor_qos())?,
        state: m.publisher("pub", "state", PACKAGE, "RigState", reliable_qos(10))?,
        clock: if sim_time {
            Some(m.publisher("pub", "/clock", "rosgraph_msgs", "Clock", reliable_qos(1))?)
        } else {
            None
        },
        diagnostics: m.publisher(
            "pub",
            "/diagnostics",
            "diagnostic_msgs",
            "DiagnosticArray",
            reliable_qos(10),
        )?,
    };
    let subs = Subscriptions {
        speed: m.subscription("sub", "speed_command", "SpeedCommand")?,
        sfd: m.subscription("sub", "sfd_enable", "SfdEnable")?,
        defect: m.subscription("sub", "defect_command", "DefectCommand")?,
    };
    Ok((pubs, subs, m.names))
}
