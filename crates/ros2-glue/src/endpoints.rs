//! Publishers and subscriptions under their remapped names (`-r FROM:=TO`,
//! relative, absolute and `~/private` names), with a list of what was
//! created for the start-up log.

use ros2_client::dds::rustdds::Topic;
use ros2_client::{CreateError, MessageTypeName, Name, Node, Publisher, QosProfile, Subscription};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::inbox::{Checked, Inbox, READER_DEPTH};
use crate::qos;
use crate::ros_args::RosArgs;
use crate::serialized::{CdrPayload, PassThrough, SerializedPublisher};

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

/// Publisher or subscription.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The node publishes.
    Publisher,
    /// The node subscribes.
    Subscription,
}

/// One endpoint as created.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// Publisher or subscription.
    pub role: Role,
    /// Fully qualified topic name, after remapping.
    pub topic: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
}

/// Creates a node's endpoints under their resolved names.
pub struct Endpoints<'a> {
    node: &'a mut Node,
    args: &'a RosArgs,
    name: String,
    ns: String,
    created: Vec<Endpoint>,
}

impl<'a> Endpoints<'a> {
    /// Endpoints of `node`, named `name` in namespace `ns`, remapped by
    /// `args`.
    pub fn new(node: &'a mut Node, args: &'a RosArgs, name: &str, ns: &str) -> Self {
        Self {
            node,
            args,
            name: name.to_string(),
            ns: ns.to_string(),
            created: Vec::new(),
        }
    }

    /// The fully qualified name of `topic` after remapping.
    pub fn resolve(&self, topic: &str) -> String {
        self.args.resolve_topic(&self.name, &self.ns, topic)
    }

    fn topic(
        &mut self,
        role: Role,
        relative: &str,
        pkg: &str,
        ty: &str,
        qos: &QosProfile,
    ) -> Result<(Topic, String), TopicError> {
        let full = self.resolve(relative);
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
        self.created.push(Endpoint {
            role,
            topic: full.clone(),
            type_name: format!("{pkg}/msg/{ty}"),
        });
        Ok((topic, full))
    }

    /// A publisher of `pkg/msg/ty` on `relative`.
    pub fn publisher<M: Serialize>(
        &mut self,
        relative: &str,
        pkg: &str,
        ty: &str,
        qos: QosProfile,
    ) -> Result<Publisher<M>, TopicError> {
        let (t, full) = self.topic(Role::Publisher, relative, pkg, ty, &qos)?;
        self.node
            .create_publisher::<M>(&t, Some(qos))
            .map_err(|source| TopicError::Create { name: full, source })
    }

    /// A publisher of `pkg/msg/ty` on `relative` that sends CDR the caller
    /// wrote ([`crate::serialized`]).
    pub fn serialized_publisher(
        &mut self,
        relative: &str,
        pkg: &str,
        ty: &str,
        qos: QosProfile,
    ) -> Result<SerializedPublisher, TopicError> {
        let (t, full) = self.topic(Role::Publisher, relative, pkg, ty, &qos)?;
        self.node
            .create_datawriter::<CdrPayload, PassThrough>(&t, Some(qos))
            .map(SerializedPublisher::new)
            .map_err(|source| TopicError::Create { name: full, source })
    }

    /// A subscription to `pkg/msg/ty` on `relative`.
    pub fn subscription<M: 'static>(
        &mut self,
        relative: &str,
        pkg: &str,
        ty: &str,
        qos: QosProfile,
    ) -> Result<Subscription<M>, TopicError> {
        let (t, full) = self.topic(Role::Subscription, relative, pkg, ty, &qos)?;
        self.node
            .create_subscription::<M>(&t, Some(qos))
            .map_err(|source| TopicError::Create { name: full, source })
    }

    /// A command inbox on `relative` (see [`crate::inbox`]): a reliable
    /// subscription keeping last `depth`, and the best-effort one beside it
    /// that is read, keeping last [`READER_DEPTH`].
    pub fn inbox<M: DeserializeOwned + 'static>(
        &mut self,
        relative: &str,
        pkg: &str,
        ty: &str,
        depth: usize,
    ) -> Result<Inbox<M>, TopicError> {
        let reliable_qos = qos::reliable(depth);
        let (t, full) = self.topic(Role::Subscription, relative, pkg, ty, &reliable_qos)?;
        let create = |node: &mut Node, qos: QosProfile| {
            node.create_subscription::<Checked<M>>(&t, Some(qos))
                .map_err(|source| TopicError::Create {
                    name: full.clone(),
                    source,
                })
        };
        let reliable = create(self.node, reliable_qos)?;
        let reader = create(
            self.node,
            qos::sensor_data().history(ros2_client::qos::History::KeepLast {
                depth: READER_DEPTH.max(depth),
            }),
        )?;
        Ok(Inbox::new(full, reader, reliable))
    }

    /// What was created, in order.
    pub fn finish(self) -> Vec<Endpoint> {
        self.created
    }
}
