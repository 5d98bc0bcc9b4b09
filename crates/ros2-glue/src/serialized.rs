//! A publisher of messages the caller serialized itself (rclcpp's publish
//! of a `SerializedMessage`): ros2-client serializes through serde, one
//! call per element, which for a `float64[]` of thousands of samples costs
//! more than the copy a hand-written encoder needs. The bytes are handed
//! to RustDDS as they are ([`PassThrough`]), behind the encapsulation
//! header RustDDS writes (CDR, little endian): the caller gives the CDR
//! payload without that header.

use ros2_client::dds::rustdds::bytes::Bytes;
use ros2_client::dds::rustdds::no_key::{DataWriter, SerializerAdapter};
use ros2_client::dds::rustdds::{RTPSEntity, RepresentationIdentifier, Timestamp};
use ros2_client::{Node, WriteError};

/// The encapsulation header RustDDS writes before a [`CdrPayload`] (CDR,
/// little endian, no options): what a bag or a Foxglove client gets first.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A message's CDR payload (little endian, the encapsulation header not
/// included), as its publisher sends it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CdrPayload(pub Bytes);

impl From<Vec<u8>> for CdrPayload {
    /// Takes the buffer without a copy.
    fn from(bytes: Vec<u8>) -> Self {
        Self(Bytes::from(bytes))
    }
}

/// The serializer adapter that sends a [`CdrPayload`] as it is.
pub struct PassThrough;

impl SerializerAdapter<CdrPayload> for PassThrough {
    type Error = std::convert::Infallible;

    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }

    fn to_bytes(value: &CdrPayload) -> Result<Bytes, Self::Error> {
        // A reference count, not a copy.
        Ok(value.0.clone())
    }
}

/// A publisher of ready CDR payloads, created by
/// [`crate::endpoints::Endpoints::serialized_publisher`].
pub struct SerializedPublisher {
    writer: DataWriter<CdrPayload, PassThrough>,
}

impl SerializedPublisher {
    pub(crate) fn new(writer: DataWriter<CdrPayload, PassThrough>) -> Self {
        Self { writer }
    }

    /// Publish `payload`, stamped now (as ros2-client's `Publisher::publish`).
    ///
    /// # Errors
    /// As `Publisher::publish`: a reliable reader's window full
    /// (`WouldBlock`), the DDS stack gone.
    pub fn publish(&self, payload: CdrPayload) -> Result<(), WriteError<CdrPayload>> {
        self.writer
            .write(payload, Some(Timestamp::now()))
            .map_err(Into::into)
    }

    /// Whether a payload published now is sent to a subscription: one is
    /// matched in the DDS stack (exact, no lock; the node's graph learns of
    /// a match later). While it is false, a payload published on a volatile
    /// topic reaches no subscription, now or later, so it need not be built.
    pub fn has_matched_subscriptions(&self) -> bool {
        self.writer.has_matched_readers()
    }

    /// Matched subscriptions now; `node` must be the node that created this
    /// publisher.
    pub fn get_subscription_count(&self, node: &Node) -> usize {
        node.get_subscription_count(self.writer.guid())
    }
}
