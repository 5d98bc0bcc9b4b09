//! QoS presets that interoperate with rclpy/rclcpp's usual profiles.
//!
//! A best-effort publisher never reaches a reliable subscriber, so sensor
//! streams are best effort (any `qos_profile_sensor_data` subscriber
//! matches), while commands and state are reliable. Reliable writers here
//! never block the caller: a reader whose window is full costs a dropped,
//! counted message, not a stalled loop.

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::QosProfile;

/// Sensor data: best effort, volatile, keep last 10 (SensorDataQoS
/// subscribers, depth 5, match).
pub fn sensor_data() -> QosProfile {
    QosProfile::default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Reliable, volatile, keep last `depth`; a full reader window fails the
/// write at once instead of waiting (a loop must not stall on a slow peer).
pub fn reliable(depth: usize) -> QosProfile {
    QosProfile::default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// As [`reliable`], but transient local: the writer keeps its last `depth`
/// messages for readers that join later (volatile readers match it too).
pub fn reliable_transient_local(depth: usize) -> QosProfile {
    reliable(depth).durability(Durability::TransientLocal)
}

/// Service requests and replies: reliable, volatile, keep last
/// [`SERVICE_DEPTH`]. ros2-client's own parameter services keep only the
/// last request, which loses requests that arrive together (several
/// clients at once); rclcpp's services keep 10, the rig keeps more.
pub fn services() -> QosProfile {
    QosProfile::default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast {
            depth: SERVICE_DEPTH,
        })
}

/// History depth of [`services`].
pub const SERVICE_DEPTH: usize = 100;
