//! The ROS 2 messages the node speaks: the plain serde structs of
//! [`rotor_session::interface`] (no ROS there), wrapped in [`Ros`] for
//! ros2-client.
//!
//! RustDDS serializes these with CDR, so a struct lists the .msg fields in
//! order with the matching primitive (float64 → f64, uint32 → u32, uint64 →
//! u64, bool → bool, byte/uint8 → u8, string → String, T[] → `Vec<T>`, a
//! nested message → a nested struct); alignment is the serializer's job.
//! Discovery matches on the type name only, so a drifted layout would go
//! unnoticed on the wire: the test at the bottom compares `msg/*.msg` with
//! these structs field by field (`ros2_glue::layout`).

use ros2_client::Message;
use serde::{Deserialize, Serialize};

pub use rotor_session::diagnosis::{FaultReport, RigTruth, Score};
pub use rotor_session::interface::{
    Clock, DefectCommand, DiagnosticArray, DiagnosticStatus, Header, KeyValue, RigState, SfdEnable,
    SpeedCommand, Time,
};

/// A message of [`rotor_session::interface`] as a ros2-client message (the
/// orphan rule forbids implementing `Message` on the library's types
/// directly); serialized exactly as the inner struct.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Ros<T>(pub T);

impl<T: Serialize + serde::de::DeserializeOwned> Message for Ros<T> {}

#[cfg(test)]
mod layout_tests {
    //! The .msg files against the structs: names, order and primitive types
    //! of every field, recursively.
    use super::*;
    use ros2_glue::layout::{check, MsgDir};
    use rotor_session::diagnosis::DefectTruth;
    use rotor_session::interface::SampleBlock;
    use std::collections::BTreeMap;
    use std::path::Path;

    fn msg_dir() -> MsgDir {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../msg/msg");
        MsgDir::new(
            rotor_session::interface::MessageType::SAMPLE_BLOCK.package(),
            dir,
        )
    }

    #[test]
    fn every_msg_file_has_a_struct_and_every_struct_matches() {
        let src = msg_dir();
        let block = SampleBlock {
            channel_names: vec!["x".into()],
            data: vec![0.0],
            ..Default::default()
        };
        let diag = DiagnosticArray {
            status: vec![DiagnosticStatus {
                values: vec![KeyValue::default()],
                ..Default::default()
            }],
            ..Default::default()
        };
        let clock = Clock { clock: Time::ZERO };
        let state = RigState {
            support_names: vec!["lp_front".into()],
            sfd_enabled: vec![true],
            sfd_max_eccentricity: vec![0.5],
            ..Default::default()
        };
        let checks = [
            (
                "SampleBlock",
                check(&src, "rotor_rig_msgs/SampleBlock", &block),
            ),
            (
                "SpeedCommand",
                check(
                    &src,
                    "rotor_rig_msgs/SpeedCommand",
                    &SpeedCommand::default(),
                ),
            ),
            (
                "SfdEnable",
                check(
                    &src,
                    "rotor_rig_msgs/SfdEnable",
                    &SfdEnable {
                        enabled: vec![true],
                    },
                ),
            ),
            (
                "DefectCommand",
                check(
                    &src,
                    "rotor_rig_msgs/DefectCommand",
                    &DefectCommand::default(),
                ),
            ),
            ("RigState", check(&src, "rotor_rig_msgs/RigState", &state)),
            (
                "DefectTruth",
                check(&src, "rotor_rig_msgs/DefectTruth", &DefectTruth::default()),
            ),
            (
                "RigTruth",
                check(
                    &src,
                    "rotor_rig_msgs/RigTruth",
                    &RigTruth {
                        defects: vec![DefectTruth::default()],
                        slipping_defect_lines_hz: vec![1.0],
                        ..Default::default()
                    },
                ),
            ),
            (
                "FaultReport",
                check(&src, "rotor_rig_msgs/FaultReport", &FaultReport::default()),
            ),
            (
                "Score",
                check(&src, "rotor_rig_msgs/Score", &Score::default()),
            ),
            (
                "rosgraph_msgs/Clock",
                check(&src, "rosgraph_msgs/Clock", &clock),
            ),
            (
                "diagnostic_msgs/DiagnosticArray",
                check(&src, "diagnostic_msgs/DiagnosticArray", &diag),
            ),
        ];
        let results: BTreeMap<&str, Vec<String>> = checks
            .into_iter()
            .map(|(name, r)| (name, r.unwrap_or_else(|e| panic!("{name}: {e}"))))
            .collect();
        // Every .msg file in msg/msg must have its struct above.
        let files = src.names().expect("msg/msg");
        let missing: Vec<&String> = files
            .iter()
            .filter(|f| !results.contains_key(f.as_str()))
            .collect();
        assert!(
            missing.is_empty(),
            "msg files without a Rust struct: {missing:?}"
        );
        let drift: Vec<String> = results.into_values().flatten().collect();
        assert!(
            drift.is_empty(),
            "the Rust structs drifted from msg/:\n{}",
            drift.join("\n")
        );
    }

    #[test]
    fn the_checker_sees_a_drift() {
        #[derive(Serialize)]
        struct Wrong {
            target_lp_speed_rad_s: f64,
            speed_ratio: f64,
            ramp_rate_rad_s2: f32,
        }
        let w = Wrong {
            target_lp_speed_rad_s: 0.0,
            speed_ratio: 0.0,
            ramp_rate_rad_s2: 0.0,
        };
        let out = check(&msg_dir(), "rotor_rig_msgs/SpeedCommand", &w).unwrap();
        assert_eq!(out.len(), 2, "{out:?}");
    }
}

#[cfg(test)]
mod block_encoding_tests {
    //! The blocks' publishers send `SampleBlock::write_cdr`'s bytes: they
    //! must be those ros2-client's serde path sent before (RustDDS's CDR
    //! adapter, the same encapsulation header in front).
    use super::*;
    use ros2_client::dds::rustdds::no_key::SerializerAdapter;
    use ros2_client::dds::rustdds::serialization::CDRSerializerAdapter;
    use ros2_glue::serialized::{CdrPayload, PassThrough};
    use rotor_session::interface::SampleBlock;

    #[test]
    fn the_hand_written_block_cdr_is_the_serde_cdr_byte_for_byte() {
        // String lengths 0-7 put every padding case in front of the rate,
        // the names, the unit and the samples.
        for (frame, unit, names, n) in [
            ("", "", vec![], 0),
            ("d", "m", vec!["x"], 1),
            ("ab", "m/s^2", vec!["lp_front_x", ""], 3),
            ("abcdefg", "rad", vec!["a", "bc", "def"], 512),
        ] {
            let block = SampleBlock {
                header: Header {
                    stamp: Time {
                        sec: -7,
                        nanosec: 999_999_999,
                    },
                    frame_id: frame.into(),
                },
                sample_rate_hz: 25_600.0,
                channel_names: names.iter().map(|s| s.to_string()).collect(),
                unit: unit.into(),
                samples_per_channel: n as u32,
                data: (0..n * names.len().max(1))
                    .map(|k| (k as f64 * 0.37).sin() * 1e-5)
                    .collect(),
            };
            let serde = CDRSerializerAdapter::<Ros<SampleBlock>>::to_bytes(&Ros(block.clone()))
                .expect("serializable");
            let by_hand = CdrPayload::from(block.cdr_payload().expect("short"));
            let sent = PassThrough::to_bytes(&by_hand).expect("infallible");
            assert_eq!(sent, serde, "frame {frame:?} unit {unit:?} n {n}");
            assert_eq!(
                PassThrough::output_encoding(),
                CDRSerializerAdapter::<Ros<SampleBlock>>::output_encoding()
            );
        }
    }
}
