//! The node's configuration as ROS parameters.
//!
//! The configuration is the tool's YAML (`RigConfig`), read in ROS
//! params-file form (`rotor_rig: ros__parameters: …`) and from `-p`
//! overrides, in command-line order. Nested keys and dotted keys are the
//! same thing (`supports: {lp_front: {damping: 900.0}}` ≡
//! `supports.lp_front.damping: 900.0`). Two names are not configuration
//! paths: `preset` (start from a built-in preset, default `defect`; the other
//! keys override it) and `real_time_factor` (an alias of
//! `node.real_time_factor`). `use_sim_time` is accepted as in every ROS node.
//!
//! Every value is checked by the library (`config::apply_override` and
//! `RigConfig::from_value`), so a bad value is refused with the library's
//! message naming the field and the rule.

use std::path::Path;

use ros2_client::ParameterValue;
use rotor_rig::config::{apply_override, ConfigError, RigConfig, PRESETS};
use rotor_rig::scenario::Scenario;
use serde_yaml::Value;

use crate::ros_args::ParamItem;

/// Parameter naming the built-in preset to start from.
pub const PRESET: &str = "preset";
/// Parameter naming a scenario to run from the start (a built-in name or a
/// file); empty for none.
pub const SCENARIO: &str = "scenario";
/// The preset used when none is given.
pub const DEFAULT_PRESET: &str = "defect";
/// Top-level alias of `node.real_time_factor`.
pub const RTF_ALIAS: &str = "real_time_factor";
/// The configuration path of the real-time factor.
pub const RTF: &str = "node.real_time_factor";
/// Parameters that can be set while the node runs.
pub const LIVE: [&str; 6] = [
    RTF,
    "node.status_period_s",
    "node.on_blow_up",
    "dampers.lp_front.enabled",
    "dampers.lp_rear.enabled",
    "dampers.hp_front.enabled",
];

/// A parameter source that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// Unreadable file.
    #[error("--params-file {file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not a parameter file.
    #[error("--params-file {file}: {message}")]
    Format {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A value that is not usable for its name.
    #[error("parameter `{name}` ({origin}): {message}")]
    Value {
        /// The parameter.
        name: String,
        /// Where it came from.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// The library refused the configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The scenario cannot be read or run (file, line and reason).
    #[error("parameter `scenario`: {0}")]
    Scenario(#[from] rotor_rig::scenario::ScenarioError),
}

/// One parameter assignment, from a file or `-p`.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Dotted name.
    pub name: String,
    /// The YAML value.
    pub value: Value,
    /// `--params-file F` or `-p`, for messages.
    pub origin: String,
}

/// The configuration the node starts with.
#[derive(Debug, Clone, PartialEq)]
pub struct Startup {
    /// The validated configuration.
    pub config: RigConfig,
    /// The preset it started from.
    pub preset: String,
    /// `use_sim_time`, when given.
    pub use_sim_time: Option<bool>,
    /// The scenario to run from the start (`scenario` parameter), with the
    /// name or path it was given by.
    pub scenario: Option<(String, Scenario)>,
    /// Warnings (e.g. a file with no section for this node).
    pub warnings: Vec<String>,
}

/// Whether a params-file section key applies to the node: `name`,
/// `/ns/name` (with or without the leading slash), `/**`, `/**/name`, `/*`.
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

/// Flatten a mapping into dotted names (in document order).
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

/// The assignments of a params file that apply to the node.
pub fn read_params_file(
    path: &Path,
    node: &str,
    fq_name: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<Assignment>, ParamError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ParamError::Read {
        file: file.clone(),
        source,
    })?;
    let doc: Value = serde_yaml::from_str(&text).map_err(|e| ParamError::Format {
        file: file.clone(),
        message: format!("not YAML: {e}"),
    })?;
    let Value::Mapping(top) = doc else {
        return Err(ParamError::Format {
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
                return Err(ParamError::Format {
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

/// All assignments for the node, in command-line order.
pub fn collect(
    items: &[ParamItem],
    node: &str,
    fq_name: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<Assignment>, ParamError> {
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
                let parsed: Value = serde_yaml::from_str(value).map_err(|e| ParamError::Value {
                    name: name.clone(),
                    origin: "-p".into(),
                    message: format!("`{value}` is not a YAML value: {e}"),
                })?;
                flatten_into(name, &parsed, "-p", &mut out);
            }
        }
    }
    Ok(out)
}

/// YAML text of a scalar, for `apply_override`.
fn scalar_text(a: &Assignment) -> Result<String, ParamError> {
    match &a.value {
        Value::Sequence(_) => Err(ParamError::Value {
            name: a.name.clone(),
            origin: a.origin.clone(),
            message: "no configuration value is a list".into(),
        }),
        Value::Null => Err(ParamError::Value {
            name: a.name.clone(),
            origin: a.origin.clone(),
            message: "empty value".into(),
        }),
        v => serde_yaml::to_string(v).map_err(|e| ParamError::Value {
            name: a.name.clone(),
            origin: a.origin.clone(),
            message: e.to_string(),
        }),
    }
}

/// Build the starting configuration from the assignments.
pub fn startup(
    assignments: &[Assignment],
    mut warnings: Vec<String>,
) -> Result<Startup, ParamError> {
    let mut preset = DEFAULT_PRESET.to_string();
    let mut use_sim_time = None;
    let mut scenario_name: Option<String> = None;
    for a in assignments {
        match a.name.as_str() {
            SCENARIO => match a.value.as_str() {
                Some("") => scenario_name = None,
                Some(s) => scenario_name = Some(s.to_string()),
                None => {
                    return Err(ParamError::Value {
                        name: a.name.clone(),
                        origin: a.origin.clone(),
                        message: "must be a string: a built-in scenario name or a file".into(),
                    })
                }
            },
            PRESET => match a.value.as_str() {
                Some(p) if PRESETS.contains(&p) => preset = p.to_string(),
                _ => {
                    return Err(ParamError::Value {
                        name: a.name.clone(),
                        origin: a.origin.clone(),
                        message: format!(
                            "{:?} is not a built-in preset (known: {})",
                            a.value,
                            PRESETS.join(", ")
                        ),
                    })
                }
            },
            "use_sim_time" => match a.value.as_bool() {
                Some(b) => use_sim_time = Some(b),
                None => {
                    return Err(ParamError::Value {
                        name: a.name.clone(),
                        origin: a.origin.clone(),
                        message: "must be true or false".into(),
                    })
                }
            },
            _ => {}
        }
    }
    // The preset's tree with every default section spelt out, so that
    // `node.*` and `acquisition.*` can be overridden even when absent.
    // With a scenario, the base is the scenario's rig (its `rig:` or else
    // the preset) with its `set:` applied, as `rotor-rig record` builds it;
    // the parameters override that.
    let scenario = match &scenario_name {
        Some(n) => Some((n.clone(), Scenario::load(n)?)),
        None => None,
    };
    let mut tree = match &scenario {
        Some((_, sc)) => sc.rig_config(&preset, &[])?.to_value(),
        None => RigConfig::preset(&preset, &[])?.to_value(),
    };
    for a in assignments {
        let name = match a.name.as_str() {
            PRESET | "use_sim_time" | SCENARIO => continue,
            RTF_ALIAS => RTF,
            other => other,
        };
        let text = scalar_text(a)?;
        apply_override(&mut tree, name, &text).map_err(|e| ParamError::Value {
            name: a.name.clone(),
            origin: a.origin.clone(),
            message: e.to_string(),
        })?;
    }
    let source = format!("ROS parameters (preset {preset})");
    let config = RigConfig::from_value(tree, &source)?;
    if config.node.real_time_factor != 1.0 && use_sim_time == Some(false) {
        warnings.push(
            "use_sim_time is false, but stamps are sim time when real_time_factor != 1".into(),
        );
    }
    if let Some((_, sc)) = &scenario {
        // Refused before anything runs, naming the line and the reason.
        sc.check(&config)?;
    }
    Ok(Startup {
        config,
        preset,
        use_sim_time,
        scenario,
        warnings,
    })
}

/// A YAML scalar as a ROS parameter value.
fn to_parameter(v: &Value) -> Option<ParameterValue> {
    Some(match v {
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::Number(n) if n.is_i64() || n.is_u64() => ParameterValue::Integer(n.as_i64()?),
        Value::Number(n) => ParameterValue::Double(n.as_f64()?),
        Value::String(s) => ParameterValue::String(s.clone()),
        Value::Tagged(t) => return to_parameter(&t.value),
        _ => return None,
    })
}

/// Every configuration value as (dotted name, parameter value), then
/// `preset` and the `real_time_factor` alias.
pub fn declared(config: &RigConfig, preset: &str) -> Vec<(String, ParameterValue)> {
    let mut flat = Vec::new();
    flatten_into("", &config.to_value(), "", &mut flat);
    let mut out: Vec<(String, ParameterValue)> = flat
        .iter()
        .filter_map(|a| Some((a.name.clone(), to_parameter(&a.value)?)))
        .collect();
    out.push((PRESET.into(), ParameterValue::String(preset.into())));
    out.push((
        RTF_ALIAS.into(),
        ParameterValue::Double(config.node.real_time_factor),
    ));
    out
}

/// YAML text of a parameter value (`None` for arrays, which no
/// configuration value is).
pub fn value_text(v: &ParameterValue) -> Option<String> {
    Some(match v {
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Double(d) if d.is_nan() => ".nan".into(),
        ParameterValue::Double(d) if d.is_infinite() => {
            if *d > 0.0 { ".inf" } else { "-.inf" }.into()
        }
        ParameterValue::Double(d) => format!("{d:?}"),
        ParameterValue::String(s) => serde_yaml::to_string(&Value::String(s.clone())).ok()?,
        _ => return None,
    })
}

/// The configuration path a parameter name stands for.
pub fn canonical(name: &str) -> &str {
    if name == RTF_ALIAS {
        RTF
    } else {
        name
    }
}

/// Whether a parameter may change while the node runs.
pub fn is_live(name: &str) -> bool {
    LIVE.contains(&canonical(name))
}

/// `current` with one parameter changed, validated by the library; the
/// error is the reason given to the peer.
pub fn with_change(
    current: &RigConfig,
    name: &str,
    value: &ParameterValue,
) -> Result<RigConfig, String> {
    let text = value_text(value)
        .map(|t| t.trim().to_string())
        .ok_or_else(|| format!("`{name}`: arrays are not accepted"))?;
    if !is_live(name) {
        return Err(format!(
            "read-only while running: restart with -p {name}:={text}"
        ));
    }
    let mut tree = current.to_value();
    apply_override(&mut tree, canonical(name), &text).map_err(|e| e.to_string())?;
    RigConfig::from_value(tree, "parameter").map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn over(name: &str, value: &str) -> ParamItem {
        ParamItem::Override {
            node: None,
            name: name.into(),
            value: value.into(),
        }
    }

    fn load(items: &[ParamItem]) -> Result<Startup, ParamError> {
        let mut w = Vec::new();
        let a = collect(items, "rotor_rig", "/rig/rotor_rig", &mut w)?;
        startup(&a, w)
    }

    #[test]
    fn default_is_preset_defect() {
        let s = load(&[]).unwrap();
        assert_eq!(s.preset, "defect");
        assert_eq!(s.config, RigConfig::preset("defect", &[]).unwrap());
        assert!(s.config.defect.present);
        assert!(s.config.dampers.by_support().iter().all(|d| !d.enabled));
    }

    #[test]
    fn params_file_then_overrides_in_order() {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(
            f,
            "/**:\n  ros__parameters:\n    preset: sfd\n    real_time_factor: 0\n\
             rotor_rig:\n  ros__parameters:\n    supports:\n      lp_front: {{damping: 900.0}}\n    \
             drive.initial_lp_speed: 400\nother_node:\n  ros__parameters:\n    gravity: 1.0\n"
        )
        .unwrap();
        let s = load(&[
            ParamItem::File(f.path().into()),
            over("supports.lp_front.damping", "950"),
            over("dampers.hp_front.enabled", "true"),
        ])
        .unwrap();
        assert_eq!(s.preset, "sfd");
        assert_eq!(s.config.node.real_time_factor, 0.0);
        assert_eq!(s.config.supports.lp_front.damping, 950.0);
        assert_eq!(s.config.drive.initial_lp_speed, 400.0);
        assert_eq!(s.config.gravity, 9.8);
        assert!(s.config.dampers.hp_front.enabled);
        assert_eq!(s.config.bearing.rollers, 34);
    }

    #[test]
    fn library_messages_name_field_and_rule() {
        let e = load(&[over("node.real_time_factor", "-2")])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("node.real_time_factor") && e.contains(">= 0"),
            "{e}"
        );
        let e = load(&[over("supports.lp_frnt.damping", "1")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("lp_frnt"), "{e}");
        let e = load(&[over("preset", "turbo")]).unwrap_err().to_string();
        assert!(e.contains("turbo") && e.contains("defect, sfd"), "{e}");
        let e = load(&[over("gravity", "[1, 2]")]).unwrap_err().to_string();
        assert!(e.contains("list"), "{e}");
    }

    #[test]
    fn node_prefixed_overrides_apply_to_this_node_only() {
        let s = load(&[
            ParamItem::Override {
                node: Some("someone_else".into()),
                name: "gravity".into(),
                value: "1.0".into(),
            },
            ParamItem::Override {
                node: Some("rotor_rig".into()),
                name: "node.state_rate_hz".into(),
                value: "50".into(),
            },
        ])
        .unwrap();
        assert_eq!(s.config.gravity, 9.8);
        assert_eq!(s.config.node.state_rate_hz, 50.0);
    }

    #[test]
    fn declared_parameters_cover_the_config() {
        let cfg = RigConfig::preset("defect", &[]).unwrap();
        let d = declared(&cfg, "defect");
        let get = |n: &str| d.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone());
        assert_eq!(
            get("supports.lp_front.damping"),
            Some(ParameterValue::Double(655.0))
        );
        assert_eq!(get("bearing.rollers"), Some(ParameterValue::Integer(8)));
        assert_eq!(get("defect.present"), Some(ParameterValue::Boolean(true)));
        assert_eq!(
            get("node.on_blow_up"),
            Some(ParameterValue::String("reset".into()))
        );
        assert_eq!(
            get("acquisition.block_size"),
            Some(ParameterValue::Integer(512))
        );
        assert_eq!(get("real_time_factor"), Some(ParameterValue::Double(1.0)));
        assert_eq!(get("preset"), Some(ParameterValue::String("defect".into())));
        // Every declared configuration value reads back into the same config.
        let items: Vec<ParamItem> = d
            .iter()
            .filter(|(k, _)| k != PRESET)
            .map(|(k, v)| over(k, &value_text(v).unwrap()))
            .collect();
        assert_eq!(load(&items).unwrap().config, cfg);
    }

    #[test]
    fn live_changes_are_validated_and_the_rest_is_read_only() {
        let cfg = RigConfig::preset("defect", &[]).unwrap();
        let c = with_change(&cfg, "real_time_factor", &ParameterValue::Double(5.0)).unwrap();
        assert_eq!(c.node.real_time_factor, 5.0);
        let e =
            with_change(&cfg, "node.real_time_factor", &ParameterValue::Double(-1.0)).unwrap_err();
        assert!(
            e.contains("node.real_time_factor") && e.contains(">= 0"),
            "{e}"
        );
        let e =
            with_change(&cfg, "real_time_factor", &ParameterValue::Double(f64::NAN)).unwrap_err();
        assert!(e.contains("finite"), "{e}");
        let e = with_change(&cfg, "gravity", &ParameterValue::Double(1.0)).unwrap_err();
        assert_eq!(e, "read-only while running: restart with -p gravity:=1.0");
        let e = with_change(
            &cfg,
            "node.on_blow_up",
            &ParameterValue::String("explode".into()),
        )
        .unwrap_err();
        assert!(e.contains("on_blow_up"), "{e}");
        let c = with_change(
            &cfg,
            "dampers.lp_rear.enabled",
            &ParameterValue::Boolean(true),
        )
        .unwrap();
        assert!(c.dampers.lp_rear.enabled);
    }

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
        for k in ["other", "/other/rotor_rig", "/*/rotor_rig"] {
            let fq = if k == "/*/rotor_rig" {
                "/a/b/rotor_rig"
            } else {
                "/rig/rotor_rig"
            };
            assert!(!section_applies(k, "rotor_rig", fq), "{k}");
        }
    }
}
