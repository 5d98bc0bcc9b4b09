//! What the node declares: every set-up value, `preset`, the
//! `real_time_factor` alias, `scenario`, `use_sim_time` and the Foxglove
//! endpoint's settings, each with its descriptor. A live parameter's
//! descriptor is its row of `live::LIVE`; every other one is read-only.

use ros2_client::ParameterValue;
use ros2_glue::parameters::{Descriptor, ParameterSet, Range};
use rotor_model::config::{DefectLocation, PRESETS};
use rotor_session::NodeConfig;

use super::live::{live, read_only_reason};
use super::{setup_values, Startup, PRESET, RTF_ALIAS, SCENARIO};

/// The bounds of a read-only setting: the `node` section's
/// (`NodeConfig::BOUNDS`) and the Foxglove port's.
fn read_only_range(name: &str) -> Option<Range> {
    if name == crate::foxglove::PORT {
        return Some(Range::Integer {
            from: 0,
            to: i64::from(u16::MAX),
            step: 1,
        });
    }
    node_range(name.strip_prefix("node.")?)
}

/// The range of a `node` field with bounds.
fn node_range(field: &str) -> Option<Range> {
    NodeConfig::bound(field).map(|b| Range::floating(b.min, b.max))
}

/// The surfaces a defect may sit on, as the rig file names them.
fn defect_locations() -> String {
    let names: Vec<&str> = DefectLocation::ALL.iter().map(|l| l.name()).collect();
    names.join(", ")
}

/// What a read-only parameter is for, in a few words (shown by `ros2 param
/// describe`); the rig file's documentation has the details.
fn description(name: &str) -> String {
    let exact = match name {
        PRESET => {
            return format!(
                "built-in preset ({}) or rig file the set-up starts from",
                PRESETS.join(", ")
            )
        }
        "defect.present" => {
            return format!(
                "a local defect sits on the inter-shaft bearing, at defect.location ({}); \
                 follows defect_command and the scenario",
                defect_locations()
            )
        }
        "defect.location" => {
            return format!(
                "the surface carrying the defect: {} (follows defect_command and the scenario)",
                defect_locations()
            )
        }
        SCENARIO => "scenario run from the start: a built-in name or a YAML file (empty: none)",
        "node.tick_period_s" => {
            "timer period, s of wall time; each tick advances real_time_factor times it"
        }
        "node.state_rate_hz" => "rate of the state topic, Hz of simulated time",
        "defect.depth" => "defect depth, m (follows defect_command and the scenario)",
        "defect.length" => "defect arc length, m (follows defect_command and the scenario)",
        "defect.initial_angle" => {
            "defect leading edge on the surface carrying it, rad (follows defect_command and \
             the scenario)"
        }
        "defect.waviness" => "0: a local defect; N > 0: N waves around the surface instead",
        "drive.initial_lp_speed" => "LP speed held from the start until commanded, rad/s",
        "drive.speed_ratio" => "HP/LP speed ratio",
        "drive.max_lp_speed" => "largest LP speed a command may ask, rad/s",
        "drive.max_ramp_rate" => "largest LP ramp rate a command may ask, rad/s^2",
        "drive.max_speed_ratio" => "largest HP/LP speed ratio a command may ask",
        "acquisition.sample_rate_hz" => {
            "sample rate of every sensor stream, Hz (divides the step rate)"
        }
        "acquisition.block_size" => "samples per channel in one SampleBlock",
        "solver.time_step" => "RK4 step, s",
        "gravity" => "gravitational acceleration along -y, m/s^2",
        "sensors.kind" => "sensor chain: realistic (filters, noise, ADC) or ideal",
        "sensors.seed" => "seed of the sensor noise streams",
        ros2_glue::parameters::USE_SIM_TIME => "follow /clock instead of the system clock",
        crate::foxglove::ENABLED => "Foxglove WebSocket endpoint (foxglove.sdk.v1) on or off",
        crate::foxglove::ADDRESS => {
            "address the Foxglove endpoint binds (127.0.0.1: this machine only)"
        }
        crate::foxglove::PORT => "port of the Foxglove endpoint (0: any free port, logged)",
        _ => "",
    };
    if !exact.is_empty() {
        return exact.to_string();
    }
    let section = name.split('.').next().unwrap_or(name);
    let what = match section {
        "rotors" => "rotor mass properties (kg, kg m^2)",
        "geometry" => "axial distances, m",
        "supports" => "elastic supports (N/m, N s/m)",
        "unbalance" => "mass unbalance eccentricity, m",
        "drive" => "speed program",
        "bearing" => "inter-shaft roller bearing",
        "defect" => "bearing defect",
        "dampers" => "squeeze film dampers (m, Pa s)",
        "solver" => "integrator",
        "acquisition" => "published sample grid",
        "node" => "live run",
        "sensors" => "sensor chains",
        "realism" => "signal environment added to the physics",
        _ => "rig set-up",
    };
    format!("{what}: rig file value `{name}`")
}

/// The descriptor of a parameter: a live one is its row of the table,
/// every other one is read-only (set it at start with `-p`).
pub fn descriptor(name: &str) -> Descriptor {
    match live(name) {
        Some(row) => {
            let mut d = Descriptor::new((row.description)(name)).constraints(row.constraints);
            if let Some(r) = row.node_field.and_then(node_range) {
                d = d.range(r);
            }
            d
        }
        None => {
            let mut d = Descriptor::new(description(name))
                .read_only()
                .constraints(read_only_reason(name, None));
            if let Some(r) = read_only_range(name) {
                d = d.range(r);
            }
            d
        }
    }
}

/// Every parameter the node declares, each with its descriptor; read-only
/// refusals say how to set the value instead.
pub fn declarations(startup: &Startup) -> ParameterSet {
    let mut set =
        ParameterSet::new().read_only_reason(|name, value| read_only_reason(name, Some(value)));
    let mut values = setup_values(&startup.setup);
    values.push((
        PRESET.into(),
        ParameterValue::String(startup.preset.clone()),
    ));
    values.push((
        RTF_ALIAS.into(),
        ParameterValue::Double(startup.setup.node.real_time_factor),
    ));
    values.push((
        SCENARIO.into(),
        ParameterValue::String(startup.scenario_name().to_string()),
    ));
    values.push((
        ros2_glue::parameters::USE_SIM_TIME.into(),
        ParameterValue::Boolean(startup.use_sim_time.unwrap_or(false)),
    ));
    values.extend(crate::foxglove::declared(startup.foxglove.as_ref()));
    for (name, value) in values {
        let d = descriptor(&name);
        set.declare(name, value, d);
    }
    set
}

#[cfg(test)]
mod tests {
    use super::super::tests::{load, over};
    use super::super::{ON_BLOW_UP, RTF};
    use super::*;
    use ros2_glue::params_file::value_text;
    use ros2_glue::ros_args::ParamItem;

    #[test]
    fn declared_parameters_cover_the_setup_and_read_back() {
        let s = load(&[]).unwrap();
        let set = declarations(&s);
        let get = |n: &str| {
            set.declarations()
                .iter()
                .find(|d| d.name == n)
                .map(|d| d.value.clone())
        };
        assert_eq!(
            get("supports.lp_front.damping"),
            Some(ParameterValue::Double(655.0))
        );
        assert_eq!(get("bearing.rollers"), Some(ParameterValue::Integer(8)));
        assert_eq!(get("defect.present"), Some(ParameterValue::Boolean(true)));
        assert_eq!(
            get(ON_BLOW_UP),
            Some(ParameterValue::String("reset".into()))
        );
        assert_eq!(
            get("acquisition.block_size"),
            Some(ParameterValue::Integer(512))
        );
        assert_eq!(
            get("sensors.kind"),
            Some(ParameterValue::String("realistic".into()))
        );
        assert_eq!(get(RTF_ALIAS), Some(ParameterValue::Double(1.0)));
        assert_eq!(get(PRESET), Some(ParameterValue::String("defect".into())));
        assert_eq!(get(SCENARIO), Some(ParameterValue::String(String::new())));
        // Every declared set-up value reads back into the same set-up.
        let items: Vec<ParamItem> = setup_values(&s.setup)
            .iter()
            .map(|(k, v)| over(k, &value_text(v).unwrap()))
            .collect();
        assert_eq!(load(&items).unwrap().setup, s.setup);
    }

    #[test]
    fn descriptors_say_what_may_change() {
        assert!(descriptor("gravity").read_only);
        assert!(descriptor("preset").read_only);
        assert!(!descriptor(RTF_ALIAS).read_only);
        assert!(!descriptor("dampers.hp_front.enabled").read_only);
        // the bounds are the session's (both names of the factor)
        for name in [RTF, RTF_ALIAS] {
            assert_eq!(
                descriptor(name).range,
                Some(Range::floating(0.0, NodeConfig::MAX_REAL_TIME_FACTOR)),
                "{name}"
            );
        }
        assert_eq!(
            descriptor("node.tick_period_s").range,
            Some(Range::floating(1e-3, 1.0))
        );
        assert!(descriptor("gravity").range.is_none());
        assert_eq!(
            descriptor("gravity").additional_constraints,
            "read-only while running: restart with -p gravity:=VALUE"
        );
        assert!(descriptor("supports.lp_front.damping")
            .description
            .contains("supports"));
    }

    /// The defect may sit on either ring or a roller: its descriptions
    /// name every location the model knows, none says "inner ring" alone.
    #[test]
    fn defect_descriptions_name_every_location() {
        for name in ["defect.present", "defect.location"] {
            let d = descriptor(name).description;
            assert!(d.contains("inner, outer, roller"), "{name}: {d}");
        }
        let s = load(&[]).unwrap();
        for d in declarations(&s).declarations() {
            let text = descriptor(&d.name).description;
            assert!(!text.is_empty(), "{}", d.name);
            assert!(!text.contains("inner ring"), "{}: {text}", d.name);
        }
    }
}
