//! ROS 2 parameter sources as rcl reads them: params files
//! (`node_name: ros__parameters: {...}`, `/**:` …) and `-p` overrides, in
//! command-line order, flattened to dotted names.
//!
//! Nested keys and dotted keys are the same thing
//! (`supports: {lp_front: {damping: 900.0}}` ≡ `supports.lp_front.damping`),
//! as in rclcpp. Values stay YAML here: what a name means and which values
//! it takes is the node's business.

use std::path::Path;

use ros2_client::ParameterValue;
use serde_yaml::Value;

use crate::ros_args::ParamItem;

/// A parameter source that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamsFileError {
    /// Unreadable file.
    #[error("--params-file {file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not a regular file, or larger than [`MAX_PARAMS_FILE_BYTES`]: refused
    /// before it is read (`/dev/zero`, a FIFO, a wrong large path).
    #[error("--params-file {file}: {what}: only a regular file of at most {limit} bytes is read (MAX_PARAMS_FILE_BYTES)", limit = MAX_PARAMS_FILE_BYTES)]
    NotReadable {
        /// The file.
        file: String,
        /// What it is instead.
        what: String,
    },
    /// Not a parameter file.
    #[error("--params-file {file}: {message}")]
    Format {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A `-p` value that is not YAML.
    #[error("parameter `{name}` (-p): `{value}` is not a YAML value: {message}")]
    Value {
        /// The parameter.
        name: String,
        /// The text given.
        value: String,
        /// What the YAML parser said.
        message: String,
    },
}

/// One parameter assignment, from a file or `-p`.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Dotted name.
    pub name: String,
    /// The YAML value (a scalar or a sequence; mappings are flattened).
    pub value: Value,
    /// `--params-file F` or `-p`, for messages.
    pub origin: String,
}

/// Whether a params-file section key applies to node `node` (fully
/// qualified `fq_name`): `name`, `/ns/name` (with or without the leading
/// slash), `/**`, `/**/name`, and `/*/name` for a node one level deep.
pub fn section_applies(key: &str, node: &str, fq_name: &str) -> bool {
    let k = key.trim();
    k == node
        || k == fq_name
        || k == fq_name.trim_start_matches('/')
        || k == "/**"
        || k == "**"
        || k == "/*"
        || k == format!("/**/{node}")
        || k == format!("/*/{node}") && fq_name.matches('/').count() == 2
}

/// Flatten `value` under `prefix` into dotted assignments, in document
/// order (a scalar gives one assignment named `prefix`).
pub fn flatten(prefix: &str, value: &Value, origin: &str) -> Vec<Assignment> {
    let mut out = Vec::new();
    flatten_into(prefix, value, origin, &mut out);
    out
}

fn flatten_into(prefix: &str, value: &Value, origin: &str, out: &mut Vec<Assignment>) {
    match value {
        Value::Mapping(map) => {
            for (k, v) in map {
                let key = match k {
                    Value::String(s) => s.clone(),
                    other => serde_yaml::to_string(other)
                        .unwrap_or_default()
                        .trim()
                        .to_string(),
                };
                let name = if prefix.is_empty() {
                    key
                } else {
                    format!("{prefix}.{key}")
                };
                flatten_into(&name, v, origin, out);
            }
        }
        Value::Tagged(t) => flatten_into(prefix, &t.value, origin, out),
        v => out.push(Assignment {
            name: prefix.to_string(),
            value: v.clone(),
            origin: origin.to_string(),
        }),
    }
}

/// The largest params file read: 1 MiB (a node's parameters are a few kB).
pub const MAX_PARAMS_FILE_BYTES: u64 = 1 << 20;

/// The text of `path`, if it is a regular file of at most
/// [`MAX_PARAMS_FILE_BYTES`] (checked before reading, and the read itself
/// stops there, should the file grow meanwhile).
fn read_bounded(path: &Path, file: &str) -> Result<String, ParamsFileError> {
    use std::io::Read;
    let read_err = |source| ParamsFileError::Read {
        file: file.to_string(),
        source,
    };
    let refuse = |what: String| ParamsFileError::NotReadable {
        file: file.to_string(),
        what,
    };
    let meta = std::fs::metadata(path).map_err(read_err)?;
    if !meta.is_file() {
        return Err(refuse("not a regular file".into()));
    }
    if meta.len() > MAX_PARAMS_FILE_BYTES {
        return Err(refuse(format!("{} bytes", meta.len())));
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .map_err(read_err)?
        .take(MAX_PARAMS_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(read_err)?;
    if text.len() as u64 > MAX_PARAMS_FILE_BYTES {
        return Err(refuse("grew past the limit while read".into()));
    }
    Ok(text)
}

/// The assignments of the params file `path` that apply to the node; a
/// file with no section for it adds a warning (rcl ignores it silently,
/// which hides typos in node names).
pub fn read_params_file(
    path: &Path,
    node: &str,
    fq_name: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<Assignment>, ParamsFileError> {
    let file = path.display().to_string();
    let text = read_bounded(path, &file)?;
    let doc: Value = serde_yaml::from_str(&text).map_err(|e| ParamsFileError::Format {
        file: file.clone(),
        message: format!("not YAML: {e}"),
    })?;
    let Value::Mapping(top) = doc else {
        return Err(ParamsFileError::Format {
            file,
            message: "expected a mapping of node names to `ros__parameters`".into(),
        });
    };
    let origin = format!("--params-file {file}");
    let mut out = Vec::new();
    let mut matched = false;
    for (k, v) in &top {
        let Some(key) = k.as_str() else { continue };
        if !section_applies(key, node, fq_name) {
            continue;
        }
        matched = true;
        match v.get("ros__parameters") {
            Some(params @ Value::Mapping(_)) => flatten_into("", params, &origin, &mut out),
            Some(Value::Null) => {}
            _ => {
                return Err(ParamsFileError::Format {
                    file,
                    message: format!("section `{key}` has no `ros__parameters` mapping"),
                })
            }
        }
    }
    if !matched {
        warnings.push(format!(
            "{origin}: no section for this node (expected `{node}:`, `{fq_name}:` or `/**:`)"
        ));
    }
    Ok(out)
}

/// Every assignment for the node, in command-line order (later ones win
/// when applied in order); `-p other_node:name:=v` is skipped.
pub fn collect(
    items: &[ParamItem],
    node: &str,
    fq_name: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<Assignment>, ParamsFileError> {
    let mut out = Vec::new();
    for item in items {
        match item {
            ParamItem::File(path) => out.extend(read_params_file(path, node, fq_name, warnings)?),
            ParamItem::Override {
                node: target,
                name,
                value,
            } => {
                if target.as_deref().is_some_and(|t| t != node) {
                    continue;
                }
                let parsed: Value =
                    serde_yaml::from_str(value).map_err(|e| ParamsFileError::Value {
                        name: name.clone(),
                        value: value.clone(),
                        message: e.to_string(),
                    })?;
                flatten_into(name, &parsed, "-p", &mut out);
            }
        }
    }
    Ok(out)
}

/// A YAML scalar as a ROS parameter value (integers stay integers, as
/// rcl types them); `None` for null, sequences and mappings.
pub fn to_parameter(v: &Value) -> Option<ParameterValue> {
    Some(match v {
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::Number(n) if n.is_i64() || n.is_u64() => ParameterValue::Integer(n.as_i64()?),
        Value::Number(n) => ParameterValue::Double(n.as_f64()?),
        Value::String(s) => ParameterValue::String(s.clone()),
        Value::Tagged(t) => return to_parameter(&t.value),
        _ => return None,
    })
}

/// YAML text of a scalar parameter value, such that it reads back as the
/// same value (`1.0` stays a float, NaN is `.nan`); `None` for arrays and
/// `NotSet`.
pub fn value_text(v: &ParameterValue) -> Option<String> {
    Some(match v {
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Double(d) if d.is_nan() => ".nan".into(),
        ParameterValue::Double(d) if d.is_infinite() => {
            if *d > 0.0 { ".inf" } else { "-.inf" }.into()
        }
        ParameterValue::Double(d) => format!("{d:?}"),
        ParameterValue::String(s) => serde_yaml::to_string(&Value::String(s.clone()))
            .ok()?
            .trim_end()
            .to_string(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn section_patterns() {
        for k in [
            "rotor_rig",
            "/rig/rotor_rig",
            "rig/rotor_rig",
            "/**",
            "/**/rotor_rig",
            "/*/rotor_rig",
        ] {
            assert!(section_applies(k, "rotor_rig", "/rig/rotor_rig"), "{k}");
        }
        assert!(!section_applies("other", "rotor_rig", "/rig/rotor_rig"));
        assert!(!section_applies(
            "/other/rotor_rig",
            "rotor_rig",
            "/rig/rotor_rig"
        ));
        assert!(!section_applies(
            "/*/rotor_rig",
            "rotor_rig",
            "/a/b/rotor_rig"
        ));
    }

    #[test]
    fn files_and_overrides_flatten_in_order() {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(
            f,
            "/**:\n  ros__parameters:\n    a: 1\nme:\n  ros__parameters:\n    b: {{c: 2.5, d: x}}\n\
             other:\n  ros__parameters:\n    e: 3\n"
        )
        .unwrap();
        let items = vec![
            ParamItem::File(f.path().into()),
            ParamItem::Override {
                node: None,
                name: "b.c".into(),
                value: "3.5".into(),
            },
            ParamItem::Override {
                node: Some("other".into()),
                name: "z".into(),
                value: "1".into(),
            },
        ];
        let mut w = Vec::new();
        let a = collect(&items, "me", "/ns/me", &mut w).unwrap();
        let names: Vec<&str> = a.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["a", "b.c", "b.d", "b.c"]);
        assert_eq!(a[3].value, Value::from(3.5));
        assert_eq!(a[3].origin, "-p");
        assert!(w.is_empty());
    }

    #[test]
    fn a_file_without_a_section_warns_and_bad_files_are_refused() {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(f, "someone:\n  ros__parameters:\n    a: 1\n").unwrap();
        let mut w = Vec::new();
        assert!(read_params_file(f.path(), "me", "/me", &mut w)
            .unwrap()
            .is_empty());
        assert_eq!(w.len(), 1);
        let mut g = tempfile::NamedTempFile::new().unwrap();
        writeln!(g, "me: 3\n").unwrap();
        let e = read_params_file(g.path(), "me", "/me", &mut w).unwrap_err();
        assert!(e.to_string().contains("ros__parameters"), "{e}");
        let e = read_params_file(Path::new("/nonexistent/x.yaml"), "me", "/me", &mut w);
        assert!(matches!(e, Err(ParamsFileError::Read { .. })));
    }

    #[test]
    fn only_a_small_regular_file_is_read() {
        let mut w = Vec::new();
        // /dev/zero would be read to the end of memory.
        let e = read_params_file(Path::new("/dev/zero"), "me", "/me", &mut w).unwrap_err();
        assert!(matches!(e, ParamsFileError::NotReadable { .. }), "{e}");
        assert!(e.to_string().contains("MAX_PARAMS_FILE_BYTES"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let e = read_params_file(dir.path(), "me", "/me", &mut w).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        // One byte over the limit, of valid YAML (a comment).
        let mut big = tempfile::NamedTempFile::new().unwrap();
        let line = format!("#{}\n", "x".repeat(1022));
        for _ in 0..1024 {
            big.write_all(line.as_bytes()).unwrap();
        }
        big.write_all(b"#").unwrap();
        let e = read_params_file(big.path(), "me", "/me", &mut w).unwrap_err();
        assert!(
            e.to_string().contains(&format!("{} bytes", (1 << 20) + 1)),
            "{e}"
        );
    }

    #[test]
    fn values_round_trip_through_yaml_text() {
        for v in [
            ParameterValue::Boolean(true),
            ParameterValue::Integer(-3),
            ParameterValue::Double(1.0),
            ParameterValue::Double(1e-6),
            ParameterValue::String("reset".into()),
            ParameterValue::String("1.0".into()),
        ] {
            let text = value_text(&v).unwrap();
            let back: Value = serde_yaml::from_str(&text).unwrap();
            assert_eq!(to_parameter(&back), Some(v), "{text}");
        }
        assert_eq!(
            value_text(&ParameterValue::Double(f64::NAN)).unwrap(),
            ".nan"
        );
        assert_eq!(value_text(&ParameterValue::IntegerArray(vec![1])), None);
    }
}
