//! The node's live parameters, one row each in [`LIVE`]: the names a row
//! goes by, its bounds (the session's `NodeConfig::BOUNDS`), what it is for
//! and what else it must obey, and how a value becomes a [`LiveChange`] (a
//! setting of the node, or a `Command` for the rig, judged by the plant's
//! rules). The descriptors (`params::descriptor`), the live sets
//! (`commands::LiveSets`) and the parameters that follow the plant
//! ([`followed`]) all read this table; every other parameter is read-only.

use ros2_client::ParameterValue;
use ros2_glue::params_file::{flatten, to_parameter, value_text};
use rotor_model::command::Command;
use rotor_model::{PerSupport, SupportPosition};
use rotor_session::{BlowUpAction, NodeConfig};

use super::{ON_BLOW_UP, RTF, RTF_ALIAS, STATUS_PERIOD};
use crate::rig_loop::{PlantChanges, RigLoop};

/// A live set the node takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LiveChange {
    /// `real_time_factor` / `node.real_time_factor`.
    RealTimeFactor(f64),
    /// `node.status_period_s`.
    StatusPeriod(f64),
    /// `node.on_blow_up`.
    OnBlowUp(BlowUpAction),
    /// A command for the rig (`dampers.<support>.enabled`), valid for the
    /// plant when it was judged.
    Rig(Command),
}

impl LiveChange {
    /// Write a setting of the node into `node` (a rig command is not one).
    pub fn apply_to(&self, node: &mut NodeConfig) {
        match *self {
            LiveChange::RealTimeFactor(v) => node.real_time_factor = v,
            LiveChange::StatusPeriod(v) => node.status_period_s = v,
            LiveChange::OnBlowUp(a) => node.on_blow_up = a,
            LiveChange::Rig(_) => {}
        }
    }

    /// The parameter value of a setting of the node (`None`: a rig
    /// command).
    pub fn setting_value(&self) -> Option<ParameterValue> {
        Some(match *self {
            LiveChange::RealTimeFactor(v) | LiveChange::StatusPeriod(v) => {
                ParameterValue::Double(v)
            }
            LiveChange::OnBlowUp(a) => ParameterValue::String(format!("{a:?}").to_lowercase()),
            LiveChange::Rig(_) => return None,
        })
    }
}

/// What a live set is judged against.
pub struct Judge<'a> {
    /// The rig as it is now (its settings and its plant).
    pub rig: &'a RigLoop,
    /// Stamps follow the wall clock (the node started at real time).
    pub wall_clock: bool,
}

/// The names of a row.
#[derive(Debug, Clone, Copy)]
pub enum LiveNames {
    /// These names, which always hold the same value.
    Fixed(&'static [&'static str]),
    /// `dampers.NAME.enabled` for each support position of the rig.
    DamperSwitch,
}

/// One live parameter.
pub struct LiveParameter {
    /// The names it goes by.
    pub names: LiveNames,
    /// The field of the `node` section whose bounds (`NodeConfig::BOUNDS`)
    /// its value obeys.
    pub node_field: Option<&'static str>,
    /// What it is for (`ros2 param describe`), for one of its names.
    pub description: fn(&str) -> String,
    /// Rules the bounds do not express.
    pub constraints: &'static str,
    /// The change a value asks for, or why it is refused.
    pub change: fn(&Judge, &str, &ParameterValue) -> Result<LiveChange, String>,
}

/// Every parameter that may be set while the node runs.
pub const LIVE: [LiveParameter; 4] = [
    LiveParameter {
        names: LiveNames::Fixed(&[RTF, RTF_ALIAS]),
        node_field: Some("real_time_factor"),
        description: |_| {
            "pacing: 1 follows the wall clock, N runs N times faster, 0 as fast as possible".into()
        },
        constraints: "",
        change: real_time_factor,
    },
    LiveParameter {
        names: LiveNames::Fixed(&[STATUS_PERIOD]),
        node_field: Some("status_period_s"),
        description: |_| "period of the console status line, s of wall time".into(),
        constraints: "",
        change: |_, name, value| match value {
            ParameterValue::Double(v) => Ok(LiveChange::StatusPeriod(*v)),
            _ => Err(wrong_type(name, value)),
        },
    },
    LiveParameter {
        names: LiveNames::Fixed(&[ON_BLOW_UP]),
        node_field: None,
        description: |_| {
            "what a numerical blow-up does: reset (restart at the commanded speed) or hold".into()
        },
        constraints: "reset or hold",
        change: |_, name, value| match value {
            ParameterValue::String(s) => serde_yaml::from_str(s)
                .map(LiveChange::OnBlowUp)
                .map_err(|_| format!("`{name}` = {s:?}: must be reset or hold")),
            _ => Err(wrong_type(name, value)),
        },
    },
    LiveParameter {
        names: LiveNames::DamperSwitch,
        node_field: None,
        description: |name| match damper_switch(name) {
            Some(p) => format!("squeeze film damper at {} switched on", p.description),
            None => "squeeze film damper switched on".into(),
        },
        constraints: "switches at any orbit: a journal beyond the wall finds it where it is \
                      (docs/PHYSICS.md 8.2)",
        change: damper_command,
    },
];

/// The row of a live parameter; `None`: the parameter is read-only.
pub fn live(name: &str) -> Option<&'static LiveParameter> {
    LIVE.iter().find(|row| match row.names {
        LiveNames::Fixed(names) => names.contains(&name),
        LiveNames::DamperSwitch => damper_switch(name).is_some(),
    })
}

/// Why a read-only parameter is refused, and how to set it instead (with
/// the value asked, if any).
pub fn read_only_reason(name: &str, value: Option<&ParameterValue>) -> String {
    let text = value.and_then(value_text);
    let text = text.as_deref().unwrap_or("VALUE");
    format!("read-only while running: restart with -p {name}:={text}")
}

/// Judge a live set against the rig as it is: the row's rule, then the
/// node's bounds; the error is the reason the peer gets.
pub fn judge(judge: &Judge, name: &str, value: &ParameterValue) -> Result<LiveChange, String> {
    let Some(row) = live(name) else {
        return Err(read_only_reason(name, Some(value)));
    };
    let change = (row.change)(judge, name, value)?;
    let mut trial = *judge.rig.live();
    change.apply_to(&mut trial);
    trial
        .check()
        .map_err(|(field, v, rule)| format!("field `node.{field}` = {v}: {rule}"))?;
    Ok(change)
}

/// The other names of `name`'s row, which follow a set of it.
pub fn aliases(name: &str) -> impl Iterator<Item = &'static str> + '_ {
    let names = match live(name).map(|row| row.names) {
        Some(LiveNames::Fixed(names)) => names,
        _ => &[],
    };
    names.iter().copied().filter(move |n| *n != name)
}

/// The support position of a damper switch `dampers.NAME.enabled` (any
/// row of `rotor_model::positions`; the node declares those of its rig).
pub fn damper_switch(name: &str) -> Option<&'static SupportPosition> {
    let place = name.strip_prefix("dampers.")?.strip_suffix(".enabled")?;
    rotor_model::positions::position(place)
}

/// The damper switch parameter of a support position.
pub fn damper_switch_name(p: &SupportPosition) -> String {
    format!("dampers.{}.enabled", p.name)
}

/// The parameters that show the plant, as it changed (dampers switched by
/// a command, a parameter or the scenario; the defect, every field of it).
pub fn followed(changes: &PlantChanges, rig: &RigLoop) -> Vec<(String, ParameterValue)> {
    let mut updates = Vec::new();
    if let Some(on) = &changes.dampers {
        let positions = rig.sim().rig().config.supports.positions();
        for (p, on) in positions.zip(on.iter().copied()) {
            updates.push((damper_switch_name(p), ParameterValue::Boolean(on)));
        }
    }
    if let Some(d) = &changes.defect {
        // The rig file's own names: the section serialised as the set-up
        // declared it.
        if let Ok(tree) = serde_yaml::to_value(d) {
            updates.extend(
                flatten("defect", &tree, "")
                    .iter()
                    .filter_map(|a| Some((a.name.clone(), to_parameter(&a.value)?))),
            );
        }
    }
    updates
}

fn wrong_type(name: &str, value: &ParameterValue) -> String {
    format!("`{name}`: wrong type {value:?}")
}

/// On the wall-clock time base (the node started at real time) stamps are
/// the wall clock's; a rig running faster than it would stamp the future
/// (measured before this rule: 40 s ahead after a while at 1000). So there
/// a live `real_time_factor` may slow the rig (0 < f <= 1: stamps fall
/// behind, never ahead) but not speed it up; to run faster, start with
/// `-p real_time_factor:=N.0` (sim time, with /clock).
fn real_time_factor(
    judge: &Judge,
    name: &str,
    value: &ParameterValue,
) -> Result<LiveChange, String> {
    match value {
        ParameterValue::Double(f) if judge.wall_clock && (*f > 1.0 || *f == 0.0) => Err(format!(
            "{f} would run ahead of the wall clock, which stamps this run (the node started at \
             real_time_factor 1): live values lie in (0, 1] here; restart with \
             -p real_time_factor:={f:?} for a faster run on sim time"
        )),
        ParameterValue::Double(f) => Ok(LiveChange::RealTimeFactor(*f)),
        _ => Err(wrong_type(name, value)),
    }
}

/// A damper switch is a `Command::Dampers` for its support alone, judged
/// by the plant's rules now, so that a set answered successful is one the
/// rig takes.
fn damper_command(judge: &Judge, name: &str, value: &ParameterValue) -> Result<LiveChange, String> {
    let ParameterValue::Boolean(on) = value else {
        return Err(wrong_type(name, value));
    };
    let supports = &judge.rig.sim().rig().config.supports;
    let i = damper_switch(name)
        .and_then(|p| supports.index_of(p.name))
        .ok_or_else(|| format!("`{name}`: this rig has no damper there"))?;
    let mut wanted = PerSupport::filled(supports.len(), None);
    wanted[i] = Some(*on);
    let command = Command::Dampers(wanted);
    command
        .validate(judge.rig.sim())
        .map_err(|e| e.to_string())?;
    Ok(LiveChange::Rig(command))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_glue::pacing::TimeBase;
    use rotor_model::config::DefectLocation;
    use rotor_session::RigSetup;

    fn rig(preset: &str) -> RigLoop {
        let setup = RigSetup::preset(preset, &[]).unwrap();
        RigLoop::new(&setup, None, TimeBase::Sim, "/rig/rotor_rig").unwrap()
    }

    #[test]
    fn live_sets_are_judged_and_the_rest_is_read_only() {
        let rig = rig("defect");
        let sim = Judge {
            rig: &rig,
            wall_clock: false,
        };
        assert_eq!(
            judge(&sim, RTF_ALIAS, &ParameterValue::Double(5.0)),
            Ok(LiveChange::RealTimeFactor(5.0))
        );
        let e = judge(&sim, RTF, &ParameterValue::Double(-1.0)).unwrap_err();
        assert!(e.contains("node.real_time_factor"), "{e}");
        let e = judge(&sim, "gravity", &ParameterValue::Double(1.0)).unwrap_err();
        assert_eq!(e, "read-only while running: restart with -p gravity:=1.0");
        let e = judge(&sim, ON_BLOW_UP, &ParameterValue::String("explode".into())).unwrap_err();
        assert!(e.contains("on_blow_up"), "{e}");
        assert_eq!(
            judge(&sim, ON_BLOW_UP, &ParameterValue::String("hold".into())),
            Ok(LiveChange::OnBlowUp(BlowUpAction::Hold))
        );
        let mut wanted = PerSupport::filled(3, None);
        wanted[1] = Some(true);
        assert_eq!(
            judge(
                &sim,
                "dampers.lp_rear.enabled",
                &ParameterValue::Boolean(true)
            ),
            Ok(LiveChange::Rig(Command::Dampers(wanted)))
        );
        // a position of the table this rig does not have
        let e = judge(
            &sim,
            "dampers.hp_rear.enabled",
            &ParameterValue::Boolean(true),
        )
        .unwrap_err();
        assert!(e.contains("no damper there"), "{e}");
    }

    #[test]
    fn on_the_wall_clock_the_factor_may_only_slow_the_rig() {
        let rig = rig("defect");
        let wall = Judge {
            rig: &rig,
            wall_clock: true,
        };
        for f in [0.0, 2.0, 1000.0] {
            let e = judge(&wall, RTF_ALIAS, &ParameterValue::Double(f)).unwrap_err();
            assert!(e.contains("ahead of the wall clock"), "{f}: {e}");
        }
        for f in [0.5, 1.0] {
            assert_eq!(
                judge(&wall, RTF, &ParameterValue::Double(f)),
                Ok(LiveChange::RealTimeFactor(f))
            );
        }
    }

    #[test]
    fn the_two_names_of_the_factor_follow_each_other() {
        assert_eq!(aliases(RTF).collect::<Vec<_>>(), [RTF_ALIAS]);
        assert_eq!(aliases(RTF_ALIAS).collect::<Vec<_>>(), [RTF]);
        assert_eq!(aliases(STATUS_PERIOD).count(), 0);
        assert_eq!(aliases("dampers.lp_front.enabled").count(), 0);
    }

    #[test]
    fn the_defect_parameters_follow_every_field_of_the_plant_s_defect() {
        let rig = rig("defect");
        let mut defect = rig.defect();
        defect.location = DefectLocation::Outer;
        defect.depth = 2e-5;
        let changes = PlantChanges {
            dampers: Some(PerSupport::filled(3, true)),
            defect: Some(defect),
        };
        let got = followed(&changes, &rig);
        let value = |n: &str| got.iter().find(|(name, _)| name == n).map(|(_, v)| v);
        assert_eq!(
            value("defect.location"),
            Some(&ParameterValue::String("outer".into()))
        );
        assert_eq!(value("defect.depth"), Some(&ParameterValue::Double(2e-5)));
        assert_eq!(value("defect.waviness"), Some(&ParameterValue::Integer(0)));
        for p in ["lp_front", "lp_rear", "hp_front"] {
            let name = format!("dampers.{p}.enabled");
            assert_eq!(value(&name), Some(&ParameterValue::Boolean(true)), "{name}");
        }
        // every name it writes is one the node declares
        let setup = RigSetup::preset("defect", &[]).unwrap();
        let declared = super::super::setup_values(&setup);
        for (name, _) in &got {
            assert!(declared.iter().any(|(n, _)| n == name), "{name}");
        }
    }
}
