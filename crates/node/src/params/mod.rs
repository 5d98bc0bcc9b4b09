//! The rig's set-up as ROS parameters: what the node starts from, what it
//! declares (with descriptors), and which sets it takes while running.
//!
//! The set-up is the tool's rig file (`rotor_session::RigSetup`: the
//! model's sections, `acquisition`, `node`, `sensors`), read in ROS
//! params-file form and from `-p` overrides in command-line order (the
//! generic reading is `ros2_glue::params_file`). Two names are not paths
//! of the file: `preset` (start from a built-in preset or a rig file, read
//! through the bounded `rotor_model::input_file` reader, default `defect`;
//! the other keys override it) and `real_time_factor` (an alias of
//! `node.real_time_factor`); `scenario` runs a scenario from the start and
//! `use_sim_time` is accepted as in every ROS node.
//!
//! Every value is checked by the library (`apply_override`, then
//! `RigSetup`'s readers and checks), so a bad value is refused with the
//! library's message naming the field and the rule.
//!
//! What the node declares is in `declared`; the parameters that may change
//! while it runs, and how, in `live` (one table).

mod declared;
mod live;

pub use declared::declarations;
pub use live::{aliases, followed, judge, Judge, LiveChange};

use ros2_client::ParameterValue;
use ros2_glue::params_file::{flatten, to_parameter, Assignment, ParamsFileError};
use rotor_model::config::{apply_override, ConfigError, PRESETS};
use rotor_scenario::Scenario;
use rotor_session::RigSetup;
use serde_yaml::Value;

/// Parameter naming the built-in preset or the rig file to start from.
pub const PRESET: &str = "preset";
/// Parameter naming a scenario to run from the start (a built-in name or a
/// file); empty for none.
pub const SCENARIO: &str = "scenario";
/// The preset used when none is given.
pub const DEFAULT_PRESET: &str = "defect";
/// Top-level alias of `node.real_time_factor`.
pub const RTF_ALIAS: &str = "real_time_factor";
/// The set-up path of the real-time factor.
pub const RTF: &str = "node.real_time_factor";
/// The set-up path of the status line's period.
pub const STATUS_PERIOD: &str = "node.status_period_s";
/// The set-up path of the reaction to a blow-up.
pub const ON_BLOW_UP: &str = "node.on_blow_up";
/// Most wall time the node lets pass between two blocks of a stream (at
/// real time): a peer subscribing to a sensor stream expects data within a
/// second, and a larger block is only a longer wait and a larger message.
pub const MAX_BLOCK_PERIOD_S: f64 = 1.0;

/// A parameter source that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// A params file or `-p` that cannot be read.
    #[error(transparent)]
    Source(#[from] ParamsFileError),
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
    /// The library refused the set-up.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The scenario cannot be read or run (file, line and reason).
    #[error("parameter `scenario`: {0}")]
    Scenario(#[from] rotor_scenario::ScenarioError),
}

/// What the node starts with.
#[derive(Debug, Clone, PartialEq)]
pub struct Startup {
    /// The validated set-up.
    pub setup: RigSetup,
    /// The preset it started from.
    pub preset: String,
    /// `use_sim_time`, when given.
    pub use_sim_time: Option<bool>,
    /// The scenario to run from the start, with the name or path it was
    /// given by.
    pub scenario: Option<(String, Scenario)>,
    /// Warnings (e.g. a file with no section for this node).
    pub warnings: Vec<String>,
    /// The Foxglove endpoint's settings (`None`: switched off).
    pub foxglove: Option<ros2_glue::foxglove::BridgeConfig>,
}

impl Startup {
    /// The scenario parameter's value (empty for none).
    pub fn scenario_name(&self) -> &str {
        self.scenario.as_ref().map_or("", |(n, _)| n.as_str())
    }
}

fn value_error(a: &Assignment, message: impl Into<String>) -> ParamError {
    ParamError::Value {
        name: a.name.clone(),
        origin: a.origin.clone(),
        message: message.into(),
    }
}

/// The value at a dotted path of the set-up tree.
fn tree_value<'a>(tree: &'a Value, dotted: &str) -> Option<&'a Value> {
    dotted
        .split('.')
        .try_fold(tree, |node, key| node.as_mapping()?.get(key))
}

/// Why an integer is refused for a double parameter: rclcpp's words (a
/// parameter's type is fixed unless declared with dynamic typing), which
/// the parameter services also answer a live set with.
fn integer_for_double(name: &str, value: i64) -> String {
    format!(
        "Wrong parameter type, parameter {name} is of type double, setting it to integer is \
         not allowed (write {value}.0)"
    )
}

/// `-p name:=2` (or `name: 2` in a params file) for a double value of the
/// set-up is refused, as it is when set live.
fn refuse_integer_for_double(tree: &Value, name: &str, a: &Assignment) -> Result<(), ParamError> {
    let declared_double = matches!(tree_value(tree, name), Some(Value::Number(n)) if n.is_f64());
    match &a.value {
        Value::Number(n) if declared_double && !n.is_f64() => {
            let v = n.as_i64().unwrap_or(i64::MAX);
            Err(value_error(a, integer_for_double(&a.name, v)))
        }
        _ => Ok(()),
    }
}

/// YAML text of a scalar assignment, for `apply_override`.
fn scalar_text(a: &Assignment) -> Result<String, ParamError> {
    match &a.value {
        Value::Sequence(_) => Err(value_error(a, "no configuration value is a list")),
        Value::Null => Err(value_error(a, "empty value")),
        v => serde_yaml::to_string(v).map_err(|e| value_error(a, e.to_string())),
    }
}

/// The names that are not paths of the rig file, read first: the preset,
/// the scenario and `use_sim_time` (the last one given of each wins).
struct Meta {
    preset: String,
    /// Where `preset` was given (for the message of a file that fails).
    preset_origin: String,
    scenario: Option<String>,
    use_sim_time: Option<bool>,
}

fn meta(assignments: &[Assignment]) -> Result<Meta, ParamError> {
    let mut m = Meta {
        preset: DEFAULT_PRESET.to_string(),
        preset_origin: "default".to_string(),
        scenario: None,
        use_sim_time: None,
    };
    for a in assignments {
        match a.name.as_str() {
            SCENARIO => match a.value.as_str() {
                Some("") => m.scenario = None,
                Some(s) => m.scenario = Some(s.to_string()),
                None => {
                    return Err(value_error(
                        a,
                        "must be a string: a built-in scenario name or a file",
                    ))
                }
            },
            PRESET => match a.value.as_str() {
                Some(p) if !p.is_empty() => {
                    m.preset = p.to_string();
                    m.preset_origin = a.origin.clone();
                }
                _ => {
                    return Err(value_error(
                        a,
                        format!(
                            "{:?}: must be a built-in preset ({}) or a rig file",
                            a.value,
                            PRESETS.join(", ")
                        ),
                    ))
                }
            },
            ros2_glue::parameters::USE_SIM_TIME => match a.value.as_bool() {
                Some(b) => m.use_sim_time = Some(b),
                None => return Err(value_error(a, "must be true or false")),
            },
            _ => {}
        }
    }
    Ok(m)
}

/// A `preset` that is neither a built-in preset nor a usable rig file.
fn preset_error(meta: &Meta, e: ConfigError) -> ParamError {
    if PRESETS.contains(&meta.preset.as_str()) {
        return e.into();
    }
    ParamError::Value {
        name: PRESET.into(),
        origin: meta.preset_origin.clone(),
        message: format!(
            "{:?} is not a built-in preset (known: {}), and as a rig file: {e}",
            meta.preset,
            PRESETS.join(", ")
        ),
    }
}

/// Build the starting set-up from the assignments: the preset's (or the
/// scenario's) rig file with every section spelt out, then each assignment
/// in order, then the library's checks.
pub fn startup(
    assignments: &[Assignment],
    mut warnings: Vec<String>,
) -> Result<Startup, ParamError> {
    let meta = meta(assignments)?;
    let foxglove = crate::foxglove::settings(assignments)?;
    // With a scenario, the base is the scenario's rig (its `rig:` or else
    // the preset) with its `set:` applied, as `rotor-rig record` builds it;
    // the parameters override that.
    let scenario = match &meta.scenario {
        Some(n) => Some((n.clone(), Scenario::load(n)?)),
        None => None,
    };
    let base = match &scenario {
        Some((_, sc)) => sc.rig_with(&meta.preset, &[], RigSetup::load)?,
        None => RigSetup::load(&meta.preset, &[]).map_err(|e| preset_error(&meta, e))?,
    };
    let mut tree = base.to_value();
    for a in assignments {
        let name = match a.name.as_str() {
            PRESET | SCENARIO | ros2_glue::parameters::USE_SIM_TIME => continue,
            n if crate::foxglove::NAMES.contains(&n) => continue,
            RTF_ALIAS => RTF,
            other => other,
        };
        refuse_integer_for_double(&tree, name, a)?;
        let text = scalar_text(a)?;
        apply_override(&mut tree, name, &text).map_err(|e| value_error(a, e.to_string()))?;
    }
    let source = format!("ROS parameters (preset {})", meta.preset);
    let text = serde_yaml::to_string(&tree).map_err(|e| ParamError::Value {
        name: "(all)".into(),
        origin: source.clone(),
        message: e.to_string(),
    })?;
    let setup = RigSetup::from_yaml_str(&text, &source, &[])?;
    if setup.node.real_time_factor != 1.0 && meta.use_sim_time == Some(false) {
        warnings.push(
            "use_sim_time is false, but stamps are sim time when real_time_factor != 1".into(),
        );
    }
    check_block_period(&setup, &source)?;
    if let Some((_, sc)) = &scenario {
        // Refused before anything runs, naming the line and the reason.
        sc.check(&setup.rig)?;
    }
    Ok(Startup {
        setup,
        preset: meta.preset,
        use_sim_time: meta.use_sim_time,
        scenario,
        warnings,
        foxglove,
    })
}

/// The node publishes a block at least every [`MAX_BLOCK_PERIOD_S`] of
/// simulated time: `acquisition.block_size / acquisition.sample_rate_hz`.
fn check_block_period(setup: &RigSetup, origin: &str) -> Result<(), ParamError> {
    let acq = &setup.acquisition;
    let period = acq.block_size as f64 / acq.sample_rate_hz;
    if period <= MAX_BLOCK_PERIOD_S {
        return Ok(());
    }
    let most = (MAX_BLOCK_PERIOD_S * acq.sample_rate_hz).floor();
    Err(ParamError::Value {
        name: "acquisition.block_size".into(),
        origin: origin.into(),
        message: format!(
            "{} samples at {} Hz is one block every {period:.3} s; the node publishes at least \
             one block every {MAX_BLOCK_PERIOD_S} s, so at most {most} samples at this rate",
            acq.block_size, acq.sample_rate_hz
        ),
    })
}

/// Every set-up value as (dotted name, parameter value).
pub fn setup_values(setup: &RigSetup) -> Vec<(String, ParameterValue)> {
    flatten("", &setup.to_value(), "")
        .iter()
        .filter_map(|a| Some((a.name.clone(), to_parameter(&a.value)?)))
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use ros2_glue::params_file::collect;
    use ros2_glue::ros_args::ParamItem;
    use std::io::Write;

    pub(crate) fn over(name: &str, value: &str) -> ParamItem {
        ParamItem::Override {
            node: None,
            name: name.into(),
            value: value.into(),
        }
    }

    pub(crate) fn load(items: &[ParamItem]) -> Result<Startup, ParamError> {
        let mut w = Vec::new();
        let a = collect(items, "rotor_rig", "/rig/rotor_rig", &mut w)?;
        startup(&a, w)
    }

    #[test]
    fn an_integer_for_a_double_is_refused_at_start_as_rclcpp_does() {
        let e = load(&[over(RTF_ALIAS, "2")]).unwrap_err().to_string();
        assert!(
            e.contains("parameter real_time_factor is of type double, setting it to integer is not allowed")
                && e.contains("write 2.0"),
            "{e}"
        );
        let e = load(&[over("supports.lp_front.damping", "900")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("is of type double"), "{e}");
        assert_eq!(
            load(&[over(RTF_ALIAS, "2.0")])
                .unwrap()
                .setup
                .node
                .real_time_factor,
            2.0
        );
        // integers stay integers
        assert!(load(&[over("acquisition.block_size", "256")]).is_ok());
        // live sets: the parameter services refuse the type before the
        // node sees it (tests/ros/test_param_types.py)
    }

    #[test]
    fn blocks_longer_than_a_second_are_refused_with_the_limit_named() {
        // 25.6 kHz (preset defect): 25 600 samples are one block a second.
        assert!(load(&[over("acquisition.block_size", "25600")]).is_ok());
        for size in ["25601", "1000000"] {
            let e = load(&[over("acquisition.block_size", size)])
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("acquisition.block_size")
                    && e.contains("at least one block every 1 s")
                    && e.contains("at most 25600 samples"),
                "{e}"
            );
        }
        // beyond the library's own bound: its rule, before any allocation
        let e = load(&[over("acquisition.block_size", "1000000000")])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("acquisition.block_size") && e.contains("1048576"),
            "{e}"
        );
    }

    /// A rig file as `preset`: the node's set-up is the file's (four
    /// supports and dampers), and it declares the fourth damper's switch.
    #[test]
    fn a_rig_file_is_a_preset_and_its_supports_are_declared() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../config/four_supports.yaml"
        );
        let s = load(&[over("preset", path)]).unwrap();
        assert_eq!(s.setup, RigSetup::load(path, &[]).unwrap());
        assert_eq!(s.setup.rig.supports.len(), 4);
        let set = declarations(&s);
        let declared = set.declarations();
        assert!(
            declared.iter().any(|d| d.name == "dampers.hp_rear.enabled"),
            "{:?}",
            declared.iter().map(|d| &d.name).collect::<Vec<_>>()
        );
    }

    #[test]
    fn default_is_preset_defect() {
        let s = load(&[]).unwrap();
        assert_eq!(s.preset, "defect");
        assert_eq!(s.setup, RigSetup::preset("defect", &[]).unwrap());
        assert!(s.setup.rig.defect.present);
        assert!(s.setup.rig.dampers.by_support().all(|d| !d.enabled));
    }

    #[test]
    fn params_file_then_overrides_in_order() {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(
            f,
            "/**:\n  ros__parameters:\n    preset: sfd\n    real_time_factor: 0.0\n\
             rotor_rig:\n  ros__parameters:\n    supports:\n      lp_front: {{damping: 900.0}}\n    \
             drive.initial_lp_speed: 400.0\nother_node:\n  ros__parameters:\n    gravity: 1.0\n"
        )
        .unwrap();
        let s = load(&[
            ParamItem::File(f.path().into()),
            over("supports.lp_front.damping", "950.0"),
            over("dampers.hp_front.enabled", "true"),
        ])
        .unwrap();
        assert_eq!(s.preset, "sfd");
        assert_eq!(s.setup.node.real_time_factor, 0.0);
        assert_eq!(s.setup.rig.supports["lp_front"].damping, 950.0);
        assert_eq!(s.setup.rig.drive.initial_lp_speed, 400.0);
        assert_eq!(s.setup.rig.gravity, 9.8);
        assert!(s.setup.rig.dampers["hp_front"].enabled);
        assert_eq!(s.setup.rig.bearing.rollers, 34);
    }

    #[test]
    fn library_messages_name_field_and_rule() {
        let e = load(&[over("node.real_time_factor", "-2.0")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("node.real_time_factor"), "{e}");
        let e = load(&[over("supports.lp_frnt.damping", "1")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("lp_frnt"), "{e}");
        let e = load(&[over("preset", "turbo")]).unwrap_err().to_string();
        assert!(
            e.contains("turbo") && e.contains("defect, sfd") && e.contains("cannot read"),
            "{e}"
        );
        let e = load(&[over("gravity", "[1, 2]")]).unwrap_err().to_string();
        assert!(e.contains("list"), "{e}");
        let e = load(&[over("gravity", "-1.0")]).unwrap_err().to_string();
        assert!(e.contains("gravity") && e.contains(">= 0"), "{e}");
    }
}
