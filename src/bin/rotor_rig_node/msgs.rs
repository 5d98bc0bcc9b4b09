//! The ROS 2 messages the node speaks: the plain serde structs of
//! [`rotor_rig::interface`] (no ROS there), wrapped in [`Ros`] for
//! ros2-client.
//!
//! RustDDS serializes these with CDR, so a struct lists the .msg fields in
//! order with the matching primitive (float64 → f64, uint32 → u32, uint64 →
//! u64, bool → bool, byte/uint8 → u8, string → String, T[] → Vec<T>, a
//! nested message → a nested struct); alignment is the serializer's job.
//! Discovery matches on the type name only, so a drifted layout would go
//! unnoticed on the wire: the test at the bottom parses `msg/*.msg` and
//! compares it with these structs field by field.

use ros2_client::Message;
use serde::{Deserialize, Serialize};

pub use rotor_rig::interface::{
    Clock, DefectCommand, DiagnosticArray, DiagnosticStatus, Header, KeyValue, RigState,
    SampleBlock, SfdEnable, SpeedCommand, Time,
};

/// A message of [`rotor_rig::interface`] as a ros2-client message (the
/// orphan rule forbids implementing `Message` on the library's types
/// directly); serialized exactly as the inner struct.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Ros<T>(pub T);

impl<T: Serialize + serde::de::DeserializeOwned> Message for Ros<T> {}

#[cfg(test)]
mod layout_tests {
    //! The .msg files against the structs: names, order and primitive types
    //! of every field, recursively, read from the structs by a recording
    //! serde serializer.
    use super::*;
    use serde::ser;
    use std::collections::BTreeMap;
    use std::path::Path;

    /// A field type, as a .msg file would name it.
    #[derive(Debug, Clone, PartialEq)]
    enum Ty {
        Prim(String),
        Seq(Box<Ty>),
        Struct(Vec<(String, Ty)>),
    }

    // ---------------------------------------------------------------- .msg side

    /// Standard types the rig's messages use, as in ROS 2 Jazzy.
    fn standard_msg(name: &str) -> Option<&'static str> {
        Some(match name {
            "std_msgs/Header" => "builtin_interfaces/Time stamp\nstring frame_id\n",
            "builtin_interfaces/Time" => "int32 sec\nuint32 nanosec\n",
            "rosgraph_msgs/Clock" => "builtin_interfaces/Time clock\n",
            "diagnostic_msgs/KeyValue" => "string key\nstring value\n",
            "diagnostic_msgs/DiagnosticStatus" => {
                "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\n\
                 string message\nstring hardware_id\nKeyValue[] values\n"
            }
            "diagnostic_msgs/DiagnosticArray" => {
                "std_msgs/Header header\nDiagnosticStatus[] status\n"
            }
            _ => return None,
        })
    }

    fn msg_dir() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("msg/msg")
    }

    fn load_msg(pkg: &str, name: &str) -> String {
        let full = format!("{pkg}/{name}");
        if let Some(text) = standard_msg(&full) {
            return text.to_string();
        }
        assert_eq!(pkg, "rotor_rig_msgs", "unknown message type {full}");
        let path = msg_dir().join(format!("{name}.msg"));
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    fn parse_type(pkg: &str, ty: &str) -> Ty {
        if let Some(inner) = ty.strip_suffix("[]") {
            return Ty::Seq(Box::new(parse_type(pkg, inner)));
        }
        assert!(!ty.contains('['), "bounded/fixed arrays are not used: {ty}");
        let prim = match ty {
            "byte" | "char" | "uint8" => Some("uint8"),
            "bool" | "int8" | "int16" | "uint16" | "int32" | "uint32" | "int64" | "uint64"
            | "float32" | "float64" | "string" => Some(ty),
            _ => None,
        };
        if let Some(p) = prim {
            return Ty::Prim(p.to_string());
        }
        let (p, n) = ty.split_once('/').unwrap_or((pkg, ty));
        let n = n.trim_start_matches("msg/");
        parse_msg(p, &load_msg(p, n))
    }

    fn parse_msg(pkg: &str, text: &str) -> Ty {
        let mut fields = Vec::new();
        for line in text.lines() {
            let line = line.split('#').next().unwrap_or("").trim();
            // Empty, or a constant (`byte OK=0`).
            if line.is_empty() || line.contains('=') {
                continue;
            }
            let mut parts = line.split_whitespace();
            let (Some(ty), Some(name)) = (parts.next(), parts.next()) else {
                panic!("cannot read line {line:?}");
            };
            fields.push((name.to_string(), parse_type(pkg, ty)));
        }
        Ty::Struct(fields)
    }

    // --------------------------------------------------------------- Rust side

    #[derive(Debug)]
    struct Fail(String);
    impl std::fmt::Display for Fail {
        fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str(&self.0)
        }
    }
    impl std::error::Error for Fail {}
    impl ser::Error for Fail {
        fn custom<T: std::fmt::Display>(msg: T) -> Self {
            Fail(msg.to_string())
        }
    }

    /// Serializes a value into its [`Ty`].
    struct Sniff;
    struct SeqSniff(Option<Ty>);
    struct StructSniff(Vec<(String, Ty)>);

    fn prim(s: &str) -> Result<Ty, Fail> {
        Ok(Ty::Prim(s.to_string()))
    }

    impl ser::Serializer for Sniff {
        type Ok = Ty;
        type Error = Fail;
        type SerializeSeq = SeqSniff;
        type SerializeTuple = ser::Impossible<Ty, Fail>;
        type SerializeTupleStruct = ser::Impossible<Ty, Fail>;
        type SerializeTupleVariant = ser::Impossible<Ty, Fail>;
        type SerializeMap = ser::Impossible<Ty, Fail>;
        type SerializeStruct = StructSniff;
        type SerializeStructVariant = ser::Impossible<Ty, Fail>;
        fn serialize_bool(self, _: bool) -> Result<Ty, Fail> {
            prim("bool")
        }
        fn serialize_i8(self, _: i8) -> Result<Ty, Fail> {
            prim("int8")
        }
        fn serialize_i16(self, _: i16) -> Result<Ty, Fail> {
            prim("int16")
        }
        fn serialize_i32(self, _: i32) -> Result<Ty, Fail> {
            prim("int32")
        }
        fn serialize_i64(self, _: i64) -> Result<Ty, Fail> {
            prim("int64")
        }
        fn serialize_u8(self, _: u8) -> Result<Ty, Fail> {
            prim("uint8")
        }
        fn serialize_u16(self, _: u16) -> Result<Ty, Fail> {
            prim("uint16")
        }
        fn serialize_u32(self, _: u32) -> Result<Ty, Fail> {
            prim("uint32")
        }
        fn serialize_u64(self, _: u64) -> Result<Ty, Fail> {
            prim("uint64")
        }
        fn serialize_f32(self, _: f32) -> Result<Ty, Fail> {
            prim("float32")
        }
        fn serialize_f64(self, _: f64) -> Result<Ty, Fail> {
            prim("float64")
        }
        fn serialize_char(self, _: char) -> Result<Ty, Fail> {
            Err(Fail("char has no CDR mapping here".into()))
        }
        fn serialize_str(self, _: &str) -> Result<Ty, Fail> {
            prim("string")
        }
        fn serialize_bytes(self, _: &[u8]) -> Result<Ty, Fail> {
            Ok(Ty::Seq(Box::new(Ty::Prim("uint8".into()))))
        }
        fn serialize_none(self) -> Result<Ty, Fail> {
            Err(Fail("Option has no .msg mapping".into()))
        }
        fn serialize_some<T: ?Sized + ser::Serialize>(self, _: &T) -> Result<Ty, Fail> {
            Err(Fail("Option has no .msg mapping".into()))
        }
        fn serialize_unit(self) -> Result<Ty, Fail> {
            Err(Fail("unit".into()))
        }
        fn serialize_unit_struct(self, _: &'static str) -> Result<Ty, Fail> {
            Err(Fail("unit struct".into()))
        }
        fn serialize_unit_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
        ) -> Result<Ty, Fail> {
            Err(Fail("enum".into()))
        }
        fn serialize_newtype_struct<T: ?Sized + ser::Serialize>(
            self,
            _: &'static str,
            v: &T,
        ) -> Result<Ty, Fail> {
            v.serialize(Sniff)
        }
        fn serialize_newtype_variant<T: ?Sized + ser::Serialize>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<Ty, Fail> {
            Err(Fail("enum".into()))
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<SeqSniff, Fail> {
            Ok(SeqSniff(None))
        }
        fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Fail> {
            Err(Fail("tuple".into()))
        }
        fn serialize_tuple_struct(
            self,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleStruct, Fail> {
            Err(Fail("tuple struct".into()))
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleVariant, Fail> {
            Err(Fail("enum".into()))
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Fail> {
            Err(Fail("map".into()))
        }
        fn serialize_struct(self, _: &'static str, _: usize) -> Result<StructSniff, Fail> {
            Ok(StructSniff(Vec::new()))
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeStructVariant, Fail> {
            Err(Fail("enum".into()))
        }
    }

    impl ser::SerializeSeq for SeqSniff {
        type Ok = Ty;
        type Error = Fail;
        fn serialize_element<T: ?Sized + ser::Serialize>(&mut self, v: &T) -> Result<(), Fail> {
            let t = v.serialize(Sniff)?;
            if self.0.as_ref().is_some_and(|old| *old != t) {
                return Err(Fail("mixed sequence".into()));
            }
            self.0 = Some(t);
            Ok(())
        }
        fn end(self) -> Result<Ty, Fail> {
            self.0
                .map(|t| Ty::Seq(Box::new(t)))
                .ok_or_else(|| Fail("empty sequence in the sample: give it one element".into()))
        }
    }

    impl ser::SerializeStruct for StructSniff {
        type Ok = Ty;
        type Error = Fail;
        fn serialize_field<T: ?Sized + ser::Serialize>(
            &mut self,
            key: &'static str,
            v: &T,
        ) -> Result<(), Fail> {
            self.0.push((key.to_string(), v.serialize(Sniff)?));
            Ok(())
        }
        fn end(self) -> Result<Ty, Fail> {
            Ok(Ty::Struct(self.0))
        }
    }

    fn rust_layout<T: ser::Serialize>(sample: &T) -> Ty {
        sample.serialize(Sniff).unwrap_or_else(|e| panic!("{e}"))
    }

    fn diff(path: &str, msg: &Ty, rust: &Ty, out: &mut Vec<String>) {
        match (msg, rust) {
            (Ty::Struct(a), Ty::Struct(b)) => {
                for i in 0..a.len().max(b.len()) {
                    match (a.get(i), b.get(i)) {
                        (Some((na, ta)), Some((nb, tb))) if na == nb => {
                            diff(&format!("{path}.{na}"), ta, tb, out)
                        }
                        (Some((na, _)), Some((nb, _))) => out.push(format!(
                            "{path}: field {i} is `{na}` in .msg, `{nb}` in Rust"
                        )),
                        (Some((na, _)), None) => {
                            out.push(format!("{path}: `{na}` missing in Rust"))
                        }
                        (None, Some((nb, _))) => out.push(format!("{path}: `{nb}` not in .msg")),
                        (None, None) => {}
                    }
                }
            }
            (Ty::Seq(a), Ty::Seq(b)) => diff(&format!("{path}[]"), a, b, out),
            (a, b) if a == b => {}
            (a, b) => out.push(format!("{path}: {a:?} in .msg, {b:?} in Rust")),
        }
    }

    fn check<T: ser::Serialize>(full: &str, sample: &T) -> Vec<String> {
        let (pkg, name) = full.split_once('/').unwrap_or(("rotor_rig_msgs", full));
        let msg = parse_msg(pkg, &load_msg(pkg, name));
        let mut out = Vec::new();
        diff(full, &msg, &rust_layout(sample), &mut out);
        out
    }

    #[test]
    fn every_msg_file_has_a_struct_and_every_struct_matches() {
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
        let mut results: BTreeMap<&str, Vec<String>> = BTreeMap::new();
        results.insert("SampleBlock", check("rotor_rig_msgs/SampleBlock", &block));
        results.insert(
            "SpeedCommand",
            check("rotor_rig_msgs/SpeedCommand", &SpeedCommand::default()),
        );
        results.insert(
            "SfdEnable",
            check("rotor_rig_msgs/SfdEnable", &SfdEnable::default()),
        );
        results.insert(
            "DefectCommand",
            check("rotor_rig_msgs/DefectCommand", &DefectCommand::default()),
        );
        results.insert(
            "RigState",
            check("rotor_rig_msgs/RigState", &RigState::default()),
        );
        let clock = Clock { clock: Time::ZERO };
        results.insert("rosgraph_msgs/Clock", check("rosgraph_msgs/Clock", &clock));
        results.insert(
            "diagnostic_msgs/DiagnosticArray",
            check("diagnostic_msgs/DiagnosticArray", &diag),
        );

        // Every .msg file in msg/msg must have its struct above.
        let mut files: Vec<String> = std::fs::read_dir(msg_dir())
            .expect("msg/msg")
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                e.file_name()
                    .to_str()?
                    .strip_suffix(".msg")
                    .map(str::to_string)
            })
            .collect();
        files.sort();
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
        let out = check("rotor_rig_msgs/SpeedCommand", &w);
        assert_eq!(out.len(), 2, "{out:?}");
    }
}
