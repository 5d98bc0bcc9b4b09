//! The node's topics, their types and QoS.
//!
//! | topic (default) | type | QoS |
//! |---|---|---|
//! | `<ns>/displacement` | rotor_rig_msgs/SampleBlock | best effort, keep last 10, volatile |
//! | `<ns>/acceleration` | rotor_rig_msgs/SampleBlock | best effort, keep last 10, volatile |
//! | `<ns>/state` | rotor_rig_msgs/RigState | reliable, keep last 10, volatile |
//! | `/clock` (sim time only) | rosgraph_msgs/Clock | reliable, keep last 1, volatile |
//! | `<ns>/truth` | rotor_rig_msgs/RigTruth | reliable, keep last 10, volatile |
//! | `<ns>/score` | rotor_rig_msgs/Score | reliable, keep last 10, volatile |
//! | `/diagnostics` | diagnostic_msgs/DiagnosticArray | reliable, keep last 10, volatile |
//! | `<ns>/speed_command` (sub) | rotor_rig_msgs/SpeedCommand | reliable, keep last 10 |
//! | `<ns>/sfd_enable` (sub) | rotor_rig_msgs/SfdEnable | reliable, keep last 10 |
//! | `<ns>/defect_command` (sub) | rotor_rig_msgs/DefectCommand | reliable, keep last 10 |
//! | `<ns>/fault_reports` (sub) | rotor_rig_msgs/FaultReport | reliable, keep last 100 |
//!
//! Reliable publishers never stall the simulation loop: when a reader's
//! window is full the message is dropped and counted (diagnostics). Each
//! command topic is an `ros2_glue::inbox::Inbox` (a reliable subscription
//! and the best-effort reader beside it), so that an unreadable message
//! cannot hold the next ones back.

use ros2_client::{Node, Publisher};
use ros2_glue::endpoints::{Endpoint, Endpoints, TopicError};
use ros2_glue::inbox::Inbox;
use ros2_glue::qos;
use ros2_glue::ros_args::RosArgs;

use crate::msgs::{
    Clock, DefectCommand, DiagnosticArray, FaultReport, RigState, RigTruth, Ros, SampleBlock,
    Score, SfdEnable, SpeedCommand,
};

/// Interface package of the rig's own messages.
pub const PACKAGE: &str = "rotor_rig_msgs";

/// Everything the node publishes.
pub struct Publishers {
    /// Displacement probe blocks.
    pub displacement: Publisher<Ros<SampleBlock>>,
    /// Housing accelerometer blocks.
    pub acceleration: Publisher<Ros<SampleBlock>>,
    /// Rig state.
    pub state: Publisher<Ros<RigState>>,
    /// Ground truth, at each state instant.
    pub truth: Publisher<Ros<RigTruth>>,
    /// The live score of the fault reports.
    pub score: Publisher<Ros<Score>>,
    /// Simulation clock (only off the wall clock).
    pub clock: Option<Publisher<Ros<Clock>>>,
    /// Diagnostics.
    pub diagnostics: Publisher<Ros<DiagnosticArray>>,
}

impl Publishers {
    /// Subscribers of each data topic (displacement, acceleration, state,
    /// /clock; 1 for /clock when it is not published).
    pub fn data_subscribers(&self, node: &Node) -> [usize; 4] {
        [
            self.displacement.get_subscription_count(node),
            self.acceleration.get_subscription_count(node),
            self.state.get_subscription_count(node),
            self.clock
                .as_ref()
                .map_or(1, |c| c.get_subscription_count(node)),
        ]
    }
}

/// The command topics.
pub struct Inboxes {
    /// Speed commands.
    pub speed: Inbox<SpeedCommand>,
    /// Damper switches.
    pub sfd: Inbox<SfdEnable>,
    /// Defect changes.
    pub defect: Inbox<DefectCommand>,
    /// Diagnosis nodes' verdicts (scored, never commands).
    pub reports: Inbox<FaultReport>,
}

/// Create the topics of node `name` in namespace `ns`, with `args`' remaps;
/// `/clock` only when `sim_time`.
pub fn create(
    node: &mut Node,
    args: &RosArgs,
    name: &str,
    ns: &str,
    sim_time: bool,
) -> Result<(Publishers, Inboxes, Vec<Endpoint>), TopicError> {
    let mut e = Endpoints::new(node, args, name, ns);
    let block = "SampleBlock";
    let pubs = Publishers {
        displacement: e.publisher("displacement", PACKAGE, block, qos::sensor_data())?,
        acceleration: e.publisher("acceleration", PACKAGE, block, qos::sensor_data())?,
        state: e.publisher("state", PACKAGE, "RigState", qos::reliable(10))?,
        truth: e.publisher("truth", PACKAGE, "RigTruth", qos::reliable(10))?,
        score: e.publisher("score", PACKAGE, "Score", qos::reliable(10))?,
        clock: if sim_time {
            Some(e.publisher("/clock", "rosgraph_msgs", "Clock", qos::reliable(1))?)
        } else {
            None
        },
        diagnostics: e.publisher(
            "/diagnostics",
            "diagnostic_msgs",
            "DiagnosticArray",
            qos::reliable(10),
        )?,
    };
    let inboxes = Inboxes {
        speed: e.inbox("speed_command", PACKAGE, "SpeedCommand", 10)?,
        sfd: e.inbox("sfd_enable", PACKAGE, "SfdEnable", 10)?,
        defect: e.inbox("defect_command", PACKAGE, "DefectCommand", 10)?,
        reports: e.inbox("fault_reports", PACKAGE, "FaultReport", 100)?,
    };
    Ok((pubs, inboxes, e.finish()))
}
