//! The `ros2msg` schemas of a bag's channels: the standard definitions
//! the tools' messages use, and a type's schema from its definition and
//! its dependencies, laid out as rosbag2 writes it.

/// `builtin_interfaces/msg/Time`.
pub const BUILTIN_INTERFACES_TIME: &str = "int32 sec\nuint32 nanosec\n";
/// `std_msgs/msg/Header`.
pub const STD_MSGS_HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
/// `rosgraph_msgs/msg/Clock`.
pub const ROSGRAPH_MSGS_CLOCK: &str = "builtin_interfaces/Time clock\n";

/// `diagnostic_msgs/msg/DiagnosticArray`.
pub const DIAGNOSTIC_MSGS_DIAGNOSTIC_ARRAY: &str =
    "std_msgs/Header header\nDiagnosticStatus[] status\n";
/// `diagnostic_msgs/msg/DiagnosticStatus`.
pub const DIAGNOSTIC_MSGS_DIAGNOSTIC_STATUS: &str = "byte OK=0\nbyte WARN=1\nbyte ERROR=2\n\
     byte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\n\
     KeyValue[] values\n";
/// `diagnostic_msgs/msg/KeyValue`.
pub const DIAGNOSTIC_MSGS_KEY_VALUE: &str = "string key\nstring value\n";
/// `rcl_interfaces/msg/Log` (what `/rosout` carries).
pub const RCL_INTERFACES_LOG: &str = "byte DEBUG=10\nbyte INFO=20\nbyte WARN=30\nbyte ERROR=40\n\
     byte FATAL=50\nbuiltin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\n\
     string file\nstring function\nuint32 line\n";

/// The definition of a standard ROS 2 type this module knows, by its full
/// name without `msg/` (`std_msgs/Header`).
pub fn standard_definition(name: &str) -> Option<&'static str> {
    Some(match name {
        "builtin_interfaces/Time" => BUILTIN_INTERFACES_TIME,
        "std_msgs/Header" => STD_MSGS_HEADER,
        "rosgraph_msgs/Clock" => ROSGRAPH_MSGS_CLOCK,
        "diagnostic_msgs/DiagnosticArray" => DIAGNOSTIC_MSGS_DIAGNOSTIC_ARRAY,
        "diagnostic_msgs/DiagnosticStatus" => DIAGNOSTIC_MSGS_DIAGNOSTIC_STATUS,
        "diagnostic_msgs/KeyValue" => DIAGNOSTIC_MSGS_KEY_VALUE,
        "rcl_interfaces/Log" => RCL_INTERFACES_LOG,
        _ => return None,
    })
}

/// The `ros2msg` schema of type `type_name` (`pkg/msg/Type`): its own
/// `definition` (else the standard one), then each of its `dependencies`
/// (`pkg/Type`, in schema order), whose texts come from
/// [`standard_definition`] or else from the caller's `own` lookup (its
/// package's types).
pub fn schema_of(
    type_name: &str,
    definition: Option<&str>,
    dependencies: &[&str],
    own: impl Fn(&str) -> Option<&'static str>,
) -> Result<String, SchemaError> {
    let text = |name: &str| {
        standard_definition(name)
            .or_else(|| own(name))
            .ok_or_else(|| SchemaError {
                type_name: type_name.to_string(),
                missing: name.to_string(),
            })
    };
    let definition = match definition {
        Some(d) => d,
        None => text(&type_name.replacen("/msg/", "/", 1))?,
    };
    let dependencies = dependencies
        .iter()
        .map(|&name| text(name).map(|t| (name, t)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ros2msg_schema(definition, &dependencies))
}

/// A type whose schema needs a definition nobody gave.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no definition of `{missing}` for the schema of {type_name}")]
pub struct SchemaError {
    /// The type whose schema was asked for.
    pub type_name: String,
    /// The type (`pkg/Type`) with no definition.
    pub missing: String,
}

/// What rosbag2 puts between the definitions of a `ros2msg` schema.
const SEPARATOR: &str =
    "================================================================================\n";

/// A `.msg` text without comments and blank lines (as the `rosbags`
/// library stores definitions).
pub fn strip_msg(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let l = line.split('#').next().unwrap_or("").trim();
        if !l.is_empty() {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

/// The `ros2msg` schema of a type: its `.msg` `definition`, then each of
/// its `dependencies` (full name such as `std_msgs/Header`, `.msg` text)
/// under `MSG: name`, separated as rosbag2 does. Every text goes through
/// [`strip_msg`].
pub fn ros2msg_schema(definition: &str, dependencies: &[(&str, &str)]) -> String {
    let mut s = strip_msg(definition);
    for (name, text) in dependencies {
        s.push_str(SEPARATOR);
        s.push_str("MSG: ");
        s.push_str(name);
        s.push('\n');
        s.push_str(&strip_msg(text));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_strips_comments_and_separates_dependencies() {
        let s = ros2msg_schema(
            "# a comment\nstd_msgs/Header header  # trailing\n\nfloat64 x\n",
            &[
                ("std_msgs/Header", STD_MSGS_HEADER),
                ("builtin_interfaces/Time", BUILTIN_INTERFACES_TIME),
            ],
        );
        assert_eq!(
            s,
            format!(
                "std_msgs/Header header\nfloat64 x\n{SEPARATOR}MSG: std_msgs/Header\n\
                 {STD_MSGS_HEADER}{SEPARATOR}MSG: builtin_interfaces/Time\n{BUILTIN_INTERFACES_TIME}"
            )
        );
    }
}
