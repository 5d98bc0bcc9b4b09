//! The node's endpoints, created from the one topic table
//! ([`rotor_session::interface::Topic::ALL`]: names, types, QoS, who
//! writes each); `docs/ROS.md` prints it.
//!
//! Reliable publishers never stall the simulation loop: when a reader's
//! window is full the message is dropped and counted (diagnostics). Each
//! command topic is an `ros2_glue::inbox::Inbox` (a reliable subscription
//! and the best-effort reader beside it), so that an unreadable message
//! cannot hold the next ones back.

use ros2_client::qos::History;
use ros2_client::{Node, Publisher, QosProfile};
use ros2_glue::endpoints::{Endpoint, Endpoints, TopicError};
use ros2_glue::inbox::{ForeignInbox, Inbox};
use ros2_glue::qos;
use ros2_glue::ros_args::RosArgs;
use ros2_glue::serialized::SerializedPublisher;
use rotor_measurement::SensorSet;
use rotor_session::interface::{Topic, TopicQos, TopicRole};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::msgs::{
    Clock, DefectCommand, DiagnosticArray, FaultReport, RigState, RigTruth, Ros, Score, SfdEnable,
    SpeedCommand,
};

/// Everything the node publishes.
pub struct Publishers {
    /// Each sensor set's blocks, with the set and its topic, in table
    /// order: `SampleBlock`s as the session's one encoder writes them
    /// (`SampleBlock::write_cdr`, the samples in one copy).
    pub blocks: Vec<(&'static SensorSet, &'static Topic, SerializedPublisher)>,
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
    /// The Foxglove endpoint, which gets what DDS gets.
    pub foxglove: Option<crate::foxglove::Foxglove>,
}

impl Publishers {
    /// Each data topic (the session's rows of the topic table, in table
    /// order: every block topic, state, truth, /clock) with its matched
    /// subscribers; /clock counts 1 when it is not published (on the wall
    /// clock nobody needs it).
    pub fn data_subscribers(&self, node: &Node) -> Vec<(&'static str, usize)> {
        Topic::published_by_session()
            .map(|topic| (topic.name, self.subscribers_of(topic, node)))
            .collect()
    }

    /// The matched subscribers of session topic `topic`.
    fn subscribers_of(&self, topic: &Topic, node: &Node) -> usize {
        if let Some(set) = topic.set {
            return self
                .blocks
                .iter()
                .find(|(s, _, _)| s.name == set.name)
                .map_or(0, |(_, _, p)| p.get_subscription_count(node));
        }
        match topic.name {
            name if name == Topic::STATE.name => self.state.get_subscription_count(node),
            name if name == Topic::TRUTH.name => self.truth.get_subscription_count(node),
            name if name == Topic::CLOCK.name => self
                .clock
                .as_ref()
                .map_or(1, |c| c.get_subscription_count(node)),
            // A session row without a publisher here: none can match it.
            _ => 0,
        }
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

impl Inboxes {
    /// Run `f` on the command inbox of `topic` (its resolved name);
    /// whether there is one.
    pub fn with_topic(&mut self, topic: &str, f: impl FnOnce(&mut dyn ForeignInbox)) -> bool {
        let all: [&mut dyn ForeignInbox; 4] = [
            &mut self.speed,
            &mut self.sfd,
            &mut self.defect,
            &mut self.reports,
        ];
        match all.into_iter().find(|i| i.topic() == topic) {
            Some(inbox) => {
                f(inbox);
                true
            }
            None => false,
        }
    }
}

/// The QoS profile of a table row.
fn profile(q: TopicQos) -> QosProfile {
    match q {
        TopicQos::SensorData => qos::sensor_data().history(History::KeepLast {
            depth: q.depth() as usize,
        }),
        TopicQos::Reliable(depth) => qos::reliable(depth as usize),
        TopicQos::ReliableTransientLocal(depth) => qos::reliable_transient_local(depth as usize),
    }
}

/// A publisher of table row `t`.
fn publisher<M: Serialize>(
    e: &mut Endpoints<'_>,
    t: &Topic,
) -> Result<Publisher<Ros<M>>, TopicError> {
    let m = t.message;
    e.publisher(t.name, m.package(), m.short_name(), profile(t.qos))
}

/// The inbox of command row `t`.
fn inbox<M: DeserializeOwned + 'static>(
    e: &mut Endpoints<'_>,
    t: &Topic,
) -> Result<Inbox<M>, TopicError> {
    let m = t.message;
    e.inbox(t.name, m.package(), m.short_name(), t.qos.depth() as usize)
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
    let mut blocks = Vec::new();
    for t in Topic::ALL.iter().filter(|t| t.role == TopicRole::Session) {
        if let Some(set) = t.set {
            let m = t.message;
            let p = e.serialized_publisher(t.name, m.package(), m.short_name(), profile(t.qos))?;
            blocks.push((set, t, p));
        }
    }
    let pubs = Publishers {
        blocks,
        state: publisher(&mut e, &Topic::STATE)?,
        truth: publisher(&mut e, &Topic::TRUTH)?,
        score: publisher(&mut e, &Topic::SCORE)?,
        clock: if sim_time {
            Some(publisher(&mut e, &Topic::CLOCK)?)
        } else {
            None
        },
        diagnostics: publisher(&mut e, &Topic::DIAGNOSTICS)?,
        foxglove: None,
    };
    let inboxes = Inboxes {
        speed: inbox(&mut e, &Topic::SPEED_COMMAND)?,
        sfd: inbox(&mut e, &Topic::SFD_ENABLE)?,
        defect: inbox(&mut e, &Topic::DEFECT_COMMAND)?,
        reports: inbox(&mut e, &Topic::FAULT_REPORTS)?,
    };
    Ok((pubs, inboxes, e.finish()))
}
