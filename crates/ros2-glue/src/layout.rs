//! Check a serde message struct against its `.msg` file, field by field.
//!
//! RustDDS serializes structs with CDR in field order, and discovery matches
//! on the type *name* only, so a struct that drifted from its `.msg` (a
//! field renamed, reordered, of another width) goes unnoticed on the wire
//! until a peer reads garbage. [`check`] reads the field names, order and
//! primitive types of a sample value through a recording serde serializer
//! and compares them, recursively, with the `.msg` definition.
//!
//! ```
//! use ros2_glue::layout::{check, Standard};
//!
//! #[derive(serde::Serialize)]
//! struct Time { sec: i32, nanosec: u32 }
//! let drift = check(&Standard, "builtin_interfaces/Time", &Time { sec: 0, nanosec: 0 }).unwrap();
//! assert!(drift.is_empty(), "{drift:?}");
//! ```

use std::path::{Path, PathBuf};

use serde::ser::{self, Serialize};

/// A layout that cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// No definition for a type.
    #[error("no .msg definition for `{0}`")]
    Unknown(String),
    /// A `.msg` line that is not `type name`.
    #[error("{ty}: cannot read line {line:?}")]
    Line {
        /// The type.
        ty: String,
        /// The line.
        line: String,
    },
    /// Bounded or fixed arrays, which the checker does not model.
    #[error("{0}: bounded and fixed-size arrays are not supported")]
    FixedArray(String),
    /// The sample cannot be read as a message (an enum, a map, an empty
    /// sequence whose element type cannot be seen …).
    #[error("the Rust sample: {0}")]
    Sample(String),
}

/// Where `.msg` texts come from.
pub trait MsgSource {
    /// The text of `pkg/name` (`name` without `msg/`), if known.
    fn text(&self, pkg: &str, name: &str) -> Option<String>;
}

/// The standard types a rig-like node usually needs, as in ROS 2 Jazzy.
pub struct Standard;

impl Standard {
    /// The definition of `pkg/Name`, if it is one of the standard types
    /// known here.
    pub fn get(full: &str) -> Option<&'static str> {
        Some(match full {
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
}

impl MsgSource for Standard {
    fn text(&self, pkg: &str, name: &str) -> Option<String> {
        Self::get(&format!("{pkg}/{name}")).map(str::to_string)
    }
}

/// A package's `msg/` folder (`NAME.msg` files), then the [`Standard`]
/// types.
pub struct MsgDir {
    /// The package name.
    pub package: String,
    /// Its folder of `.msg` files.
    pub dir: PathBuf,
}

impl MsgDir {
    /// Package `package` with its `.msg` files in `dir`.
    pub fn new(package: impl Into<String>, dir: impl Into<PathBuf>) -> Self {
        Self {
            package: package.into(),
            dir: dir.into(),
        }
    }

    /// The message names defined in the folder, sorted.
    pub fn names(&self) -> std::io::Result<Vec<String>> {
        let mut out: Vec<String> = std::fs::read_dir(&self.dir)?
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                e.file_name()
                    .to_str()?
                    .strip_suffix(".msg")
                    .map(str::to_string)
            })
            .collect();
        out.sort();
        Ok(out)
    }
}

impl MsgSource for MsgDir {
    fn text(&self, pkg: &str, name: &str) -> Option<String> {
        if pkg == self.package {
            std::fs::read_to_string(Path::new(&self.dir).join(format!("{name}.msg"))).ok()
        } else {
            Standard.text(pkg, name)
        }
    }
}

/// A field type, as a `.msg` file would name it.
#[derive(Debug, Clone, PartialEq)]
enum Ty {
    Prim(String),
    Seq(Box<Ty>),
    Struct(Vec<(String, Ty)>),
}

fn parse_type(src: &dyn MsgSource, pkg: &str, ty: &str) -> Result<Ty, LayoutError> {
    if let Some(inner) = ty.strip_suffix("[]") {
        return Ok(Ty::Seq(Box::new(parse_type(src, pkg, inner)?)));
    }
    // A bounded sequence (`T[<=N]`) is laid out in CDR as an unbounded one;
    // a bounded string (`string<=N`) as a string.
    if let Some((inner, bound)) = ty.split_once("[<=") {
        if bound
            .strip_suffix(']')
            .is_some_and(|n| n.parse::<usize>().is_ok())
        {
            return Ok(Ty::Seq(Box::new(parse_type(src, pkg, inner)?)));
        }
    }
    if ty
        .strip_prefix("string<=")
        .is_some_and(|n| n.parse::<usize>().is_ok())
    {
        return Ok(Ty::Prim("string".to_string()));
    }
    if ty.contains('[') {
        return Err(LayoutError::FixedArray(ty.to_string()));
    }
    let prim = match ty {
        "byte" | "char" | "uint8" => Some("uint8"),
        "bool" | "int8" | "int16" | "uint16" | "int32" | "uint32" | "int64" | "uint64"
        | "float32" | "float64" | "string" => Some(ty),
        _ => None,
    };
    if let Some(p) = prim {
        return Ok(Ty::Prim(p.to_string()));
    }
    let (p, n) = ty.split_once('/').unwrap_or((pkg, ty));
    let n = n.trim_start_matches("msg/");
    parse_msg(src, p, n)
}

fn parse_msg(src: &dyn MsgSource, pkg: &str, name: &str) -> Result<Ty, LayoutError> {
    let full = format!("{pkg}/{name}");
    let text = src
        .text(pkg, name)
        .ok_or_else(|| LayoutError::Unknown(full.clone()))?;
    let mut fields = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut parts = line.split_whitespace();
        let (Some(ty), Some(field)) = (parts.next(), parts.next()) else {
            return Err(LayoutError::Line {
                ty: full,
                line: line.to_string(),
            });
        };
        // A constant (`byte OK=0`, `byte OK = 0`): the `=` follows the name.
        // A bounded type (`float64[<=3]`, `string<=8`) has its `=` in the type.
        if field.contains('=') || parts.next().is_some_and(|p| p.starts_with('=')) {
            continue;
        }
        fields.push((field.to_string(), parse_type(src, pkg, ty)?));
    }
    Ok(Ty::Struct(fields))
}

/// Compare the sample's layout with the definition of `full_type`
/// (`pkg/Name`); the differences found, one line each (empty: they agree).
/// Give every sequence in the sample one element, so that its element type
/// can be seen.
pub fn check<T: Serialize>(
    source: &dyn MsgSource,
    full_type: &str,
    sample: &T,
) -> Result<Vec<String>, LayoutError> {
    let (pkg, name) = full_type
        .split_once('/')
        .ok_or_else(|| LayoutError::Unknown(full_type.to_string()))?;
    let msg = parse_msg(source, pkg, name.trim_start_matches("msg/"))?;
    let rust = sample
        .serialize(Sniff)
        .map_err(|e| LayoutError::Sample(e.0))?;
    let mut out = Vec::new();
    diff(full_type, &msg, &rust, &mut out);
    Ok(out)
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
                    (Some((na, _)), None) => out.push(format!("{path}: `{na}` missing in Rust")),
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

// ------------------------------------------------------------ the recorder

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

fn no(what: &str) -> Fail {
    Fail(format!("{what} has no .msg mapping"))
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
        Err(no("char"))
    }
    fn serialize_str(self, _: &str) -> Result<Ty, Fail> {
        prim("string")
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<Ty, Fail> {
        Ok(Ty::Seq(Box::new(Ty::Prim("uint8".into()))))
    }
    fn serialize_none(self) -> Result<Ty, Fail> {
        Err(no("Option"))
    }
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<Ty, Fail> {
        Err(no("Option"))
    }
    fn serialize_unit(self) -> Result<Ty, Fail> {
        Err(no("()"))
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Ty, Fail> {
        Err(no("a unit struct"))
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<Ty, Fail> {
        Err(no("an enum"))
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Ty, Fail> {
        v.serialize(Sniff)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Ty, Fail> {
        Err(no("an enum"))
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<SeqSniff, Fail> {
        Ok(SeqSniff(None))
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Fail> {
        Err(no("a tuple"))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Fail> {
        Err(no("a tuple struct"))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Fail> {
        Err(no("an enum"))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Fail> {
        Err(no("a map"))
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
        Err(no("an enum"))
    }
}

impl ser::SerializeSeq for SeqSniff {
    type Ok = Ty;
    type Error = Fail;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Fail> {
        let t = v.serialize(Sniff)?;
        if self.0.as_ref().is_some_and(|old| *old != t) {
            return Err(Fail("a sequence of mixed element types".into()));
        }
        self.0 = Some(t);
        Ok(())
    }
    fn end(self) -> Result<Ty, Fail> {
        self.0
            .map(|t| Ty::Seq(Box::new(t)))
            .ok_or_else(|| Fail("an empty sequence: give it one element".into()))
    }
}

impl ser::SerializeStruct for StructSniff {
    type Ok = Ty;
    type Error = Fail;
    fn serialize_field<T: ?Sized + Serialize>(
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

#[cfg(test)]
mod tests {
    use super::*;

    struct One(&'static str);
    impl MsgSource for One {
        fn text(&self, pkg: &str, name: &str) -> Option<String> {
            if (pkg, name) == ("p", "Cmd") {
                Some(self.0.to_string())
            } else {
                Standard.text(pkg, name)
            }
        }
    }

    #[derive(serde::Serialize)]
    struct Time {
        sec: i32,
        nanosec: u32,
    }
    #[derive(serde::Serialize)]
    struct Cmd {
        stamp: Time,
        speed: f64,
        names: Vec<String>,
    }

    fn cmd() -> Cmd {
        Cmd {
            stamp: Time { sec: 0, nanosec: 0 },
            speed: 0.0,
            names: vec![String::new()],
        }
    }

    #[test]
    fn a_matching_struct_passes() {
        let src =
            One("builtin_interfaces/Time stamp  # when\nfloat64 speed\nstring[] names\nint8 K=3\n");
        assert_eq!(check(&src, "p/Cmd", &cmd()).unwrap(), Vec::<String>::new());
    }

    #[test]
    fn bounded_types_are_fields_and_constants_are_not() {
        // `[<=N]` and `string<=N` hold an `=` too; they were once taken for
        // constants, and a field behind them was then compared with the wrong one.
        let src = One(
            "builtin_interfaces/Time stamp\nfloat64 speed\nstring<=8[<=3] names\n\
             int8 K = 3\nint8 L=4\n",
        );
        assert_eq!(check(&src, "p/Cmd", &cmd()).unwrap(), Vec::<String>::new());
        let src = One("builtin_interfaces/Time stamp\nfloat64[<=2] speed\nstring[] names\n");
        let out = check(&src, "p/Cmd", &cmd()).unwrap();
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(out[0].contains("speed"), "{out:?}");
    }

    #[test]
    fn drift_is_named() {
        let src = One("builtin_interfaces/Time stamp\nfloat32 speed\nstring[] name\nbool extra\n");
        let out = check(&src, "p/msg/Cmd", &cmd()).unwrap();
        assert_eq!(out.len(), 3, "{out:?}");
        assert!(out[0].contains("speed"), "{out:?}");
        assert!(
            out[1].contains("`name` in .msg, `names` in Rust"),
            "{out:?}"
        );
        assert!(out[2].contains("`extra` missing"), "{out:?}");
    }

    #[test]
    fn unusable_inputs_are_errors() {
        let src = One("float64[3] x\n");
        assert!(matches!(
            check(&src, "p/Cmd", &cmd()),
            Err(LayoutError::FixedArray(_))
        ));
        assert!(matches!(
            check(&Standard, "p/Nope", &cmd()),
            Err(LayoutError::Unknown(_))
        ));
        let empty = Cmd {
            names: vec![],
            ..cmd()
        };
        let src = One("builtin_interfaces/Time stamp\nfloat64 speed\nstring[] names\n");
        assert!(matches!(
            check(&src, "p/Cmd", &empty),
            Err(LayoutError::Sample(_))
        ));
    }
}
