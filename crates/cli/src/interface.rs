//! `rotor-rig interface`: the rig's topic table
//! (`rotor_session::interface::Topic::ALL`) for one rig, as text or JSON:
//! every topic's name, type, QoS and direction, and for a sensor set its
//! frame, unit and channels on that rig's supports. The Python side
//! (`launch-scripts/record.py`, the rclpy tests) reads it instead of
//! keeping lists of its own (docs/ROS.md, "The interface table").

use clap::Args;
use rotor_measurement::SensorSet;
use rotor_session::interface::{Topic, TopicQos, TopicRole};
use serde::Serialize;

use crate::RigArgs;

/// Arguments of `interface`.
#[derive(Args)]
pub struct InterfaceArgs {
    #[command(flatten)]
    pub rig: RigArgs,
    /// The node's namespace, for the full names.
    #[arg(long, default_value = "/rig")]
    pub namespace: String,
    /// One JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The whole table for one rig.
#[derive(Serialize)]
struct Interface {
    namespace: String,
    /// The rig's support positions, in support order.
    supports: Vec<&'static str>,
    topics: Vec<TopicRow>,
}

/// One topic.
#[derive(Serialize)]
struct TopicRow {
    /// As in the table: relative (resolved in the namespace) or absolute.
    name: &'static str,
    full_name: String,
    #[serde(rename = "type")]
    type_name: &'static str,
    qos: Qos,
    /// The node's side: `publisher` or `subscriber`.
    node: &'static str,
    /// Who writes it: `session` (the node, and every `rotor-rig record`
    /// bag), `node` (the live node alone) or `peer` (a command to the node).
    writer: &'static str,
    /// For a sensor set's blocks.
    sensor_set: Option<SetRow>,
}

/// A topic's QoS, in rclpy's words.
#[derive(Serialize)]
struct Qos {
    reliability: &'static str,
    durability: &'static str,
    history: &'static str,
    depth: u32,
}

/// A sensor set on this rig.
#[derive(Serialize)]
struct SetRow {
    frame_id: &'static str,
    unit: &'static str,
    description: &'static str,
    channels: Vec<String>,
}

impl Qos {
    fn of(qos: TopicQos) -> Self {
        let (reliability, durability) = match qos {
            TopicQos::SensorData => ("best_effort", "volatile"),
            TopicQos::Reliable(_) => ("reliable", "volatile"),
            TopicQos::ReliableTransientLocal(_) => ("reliable", "transient_local"),
        };
        Qos {
            reliability,
            durability,
            history: "keep_last",
            depth: qos.depth(),
        }
    }
}

fn table(args: &InterfaceArgs) -> Result<Interface, String> {
    let setup = args.rig.load()?;
    let rig = &setup.rig;
    let topics = Topic::ALL
        .iter()
        .map(|t| TopicRow {
            name: t.name,
            full_name: t.full_name(&args.namespace),
            type_name: t.type_name(),
            qos: Qos::of(t.qos),
            node: match t.role {
                TopicRole::Command => "subscriber",
                TopicRole::Session | TopicRole::Node => "publisher",
            },
            writer: match t.role {
                TopicRole::Session => "session",
                TopicRole::Node => "node",
                TopicRole::Command => "peer",
            },
            sensor_set: t.set.map(|set: &SensorSet| SetRow {
                frame_id: set.frame_id,
                unit: set.unit,
                description: set.description,
                channels: set.channels_of(rig).into_iter().map(|c| c.name).collect(),
            }),
        })
        .collect();
    Ok(Interface {
        namespace: args.namespace.clone(),
        supports: rig.supports.positions().map(|p| p.name).collect(),
        topics,
    })
}

/// Prints the table: one JSON object, or one line per topic (and its
/// channels).
pub fn interface(args: &InterfaceArgs) -> Result<(), String> {
    let table = table(args)?;
    if args.json {
        let text = serde_json::to_string_pretty(&table).map_err(|e| e.to_string())?;
        return outln!("{text}");
    }
    outln!(
        "namespace {}; supports: {}",
        table.namespace,
        table.supports.join(", ")
    )?;
    for t in &table.topics {
        let q = &t.qos;
        outln!(
            "{:<24} {:<38} {} {}, {} {}; the node's {}, {}",
            t.full_name,
            t.type_name,
            q.reliability,
            q.durability,
            q.history,
            q.depth,
            t.node,
            match t.writer {
                "session" => "the session's (in every `record` bag)",
                "node" => "the live node's alone",
                _ => "a peer's",
            }
        )?;
        if let Some(s) = &t.sensor_set {
            outln!(
                "    frame {}, unit {}: {}",
                s.frame_id,
                s.unit,
                s.channels.join(" ")
            )?;
        }
    }
    Ok(())
}
