//! A whole rig file: the model's sections (`rotor_model::config::RigConfig`),
//! the measurement's (`acquisition`, `sensors`) and the live run's (`node`),
//! read from one YAML document with the same `--set`/`-p` overrides and
//! checked in one place. Each layer takes its own sections; a top-level key
//! that no layer owns is an error.

use rotor_measurement::config::{AcquisitionConfig, Realism, SensorsConfig};
use rotor_measurement::sensors::SensorBank;
use rotor_measurement::{Acquisition, AcquisitionError};
use rotor_model::config::{deserialize_section, parse_document, ConfigError, RigConfig, RigSource};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What the node does when the state blows up numerically.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlowUpAction {
    /// Stop advancing and publishing; keep reporting an error diagnostic.
    Hold,
    /// Restart from the static equilibrium at the current commanded speed.
    Reset,
}

/// Settings of a live run (section `node`): pacing, the state topic's rate
/// and the reaction to a blow-up. The node reads all of them; the recorder
/// reads `state_rate_hz`, so that a recording and a live run publish the
/// same messages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeConfig {
    /// 1 paces to the wall clock, N runs N× faster, 0 as fast as possible.
    pub real_time_factor: f64,
    /// Timer period, s of wall time (each tick advances the simulation by
    /// real_time_factor × this).
    pub tick_period_s: f64,
    /// Rate of the `state` topic, Hz of simulated time.
    pub state_rate_hz: f64,
    /// Period of the console status line, s of wall time.
    pub status_period_s: f64,
    /// Reaction to a numerical blow-up.
    pub on_blow_up: BlowUpAction,
}

impl Default for NodeConfig {
    fn default() -> Self {
        Self {
            real_time_factor: 1.0,
            tick_period_s: 0.01,
            state_rate_hz: 20.0,
            status_period_s: 5.0,
            on_blow_up: BlowUpAction::Reset,
        }
    }
}

/// (field, value, rule) of a broken rule.
type Broken = (&'static str, f64, String);

/// The bounds of one setting of the `node` section (both ends allowed):
/// the rule [`NodeConfig::check`] applies, published so that the node's
/// parameter descriptors show the same bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeBound {
    /// The field of the `node` section.
    pub field: &'static str,
    /// Least value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl NodeConfig {
    /// Largest real-time factor: a tick then advances at most 1000 × 1 s.
    pub const MAX_REAL_TIME_FACTOR: f64 = 1000.0;

    /// The bounds that keep every setting servable: a tick of at most 1 s,
    /// at most 1000× real time, … (in the order of `bounded_values`).
    pub const BOUNDS: [NodeBound; 4] = [
        NodeBound {
            field: "real_time_factor",
            min: 0.0,
            max: Self::MAX_REAL_TIME_FACTOR,
        },
        NodeBound {
            field: "tick_period_s",
            min: 1e-3,
            max: 1.0,
        },
        NodeBound {
            field: "state_rate_hz",
            min: 1e-3,
            max: 1000.0,
        },
        NodeBound {
            field: "status_period_s",
            min: 0.1,
            max: 86_400.0,
        },
    ];

    /// The bounds of a field, if it has any.
    pub fn bound(field: &str) -> Option<NodeBound> {
        Self::BOUNDS.into_iter().find(|b| b.field == field)
    }

    /// The bounded fields' values, in the order of [`Self::BOUNDS`].
    fn bounded_values(&self) -> [f64; 4] {
        [
            self.real_time_factor,
            self.tick_period_s,
            self.state_rate_hz,
            self.status_period_s,
        ]
    }

    /// Check [`Self::BOUNDS`].
    pub fn check(&self) -> Result<(), Broken> {
        for (b, v) in Self::BOUNDS.iter().zip(self.bounded_values()) {
            if !(v.is_finite() && (b.min..=b.max).contains(&v)) {
                return Err((b.field, v, format!("must lie in [{}, {}]", b.min, b.max)));
            }
        }
        Ok(())
    }
}

/// Everything a run is set up from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigSetup {
    /// The physics (the model's sections).
    #[serde(flatten)]
    pub rig: RigConfig,
    /// The published sample grid.
    pub acquisition: AcquisitionConfig,
    /// The live run's settings.
    pub node: NodeConfig,
    /// The sensor chains.
    pub sensors: SensorsConfig,
    /// How much of a real machine's signal environment is added (README
    /// "Realism levels"); its defaults are already in `sensors.environment`
    /// and `rig.bearing.slip`.
    pub realism: Realism,
}

/// The sections this layer owns, beside the model's.
const SECTIONS: [&str; 4] = ["acquisition", "sensors", "node", "realism"];

impl RigSetup {
    /// Parse YAML text, apply `KEY=VALUE` overrides, then read and check
    /// every section. `source` names the text in messages.
    pub fn from_yaml_str(
        text: &str,
        source: &str,
        overrides: &[(String, String)],
    ) -> Result<Self, ConfigError> {
        let mut doc = parse_document(text, source, overrides)?;
        let rig = RigConfig::take_from(&mut doc, source)?;
        let mut section = |name: &str| doc.remove(name);
        let invalid = |field: String, value: String, rule: String| ConfigError::Invalid {
            file: source.to_string(),
            field,
            value,
            rule,
        };
        let acquisition: AcquisitionConfig = match section("acquisition") {
            Some(v) => deserialize_section(v, source, "acquisition")?,
            None => AcquisitionConfig::default(),
        };
        let sensors: SensorsConfig = match section("sensors") {
            Some(v) => deserialize_section(v, source, "sensors")?,
            None => SensorsConfig::default(),
        };
        let node: NodeConfig = match section("node") {
            Some(v) => deserialize_section(v, source, "node")?,
            None => NodeConfig::default(),
        };
        let realism: Realism = match section("realism") {
            Some(v) => deserialize_section(v, source, "realism")?,
            None => Realism::Paper,
        };
        let (mut rig, mut sensors) = (rig, sensors);
        // The level's defaults fill what the file leaves out: an
        // environment not given, a slip, a mean slip and a speed fluctuation
        // left at 0.
        if sensors.environment.is_none() {
            sensors.environment = realism.environment();
        }
        if rig.bearing.slip == 0.0 {
            rig.bearing.slip = realism.slip();
        }
        if rig.bearing.mean_slip == 0.0 {
            rig.bearing.mean_slip = realism.mean_slip();
        }
        if rig.drive.speed_fluctuation == 0.0 {
            rig.drive.speed_fluctuation = realism.speed_fluctuation();
        }
        if sensors.keyphasor.timing_jitter_s == 0.0 {
            sensors.keyphasor.timing_jitter_s = realism.keyphasor_jitter_s();
        }
        if let Some((key, _)) = doc.iter().next() {
            let key = key.as_str().unwrap_or("(not a string)").to_string();
            let known: Vec<&str> = RigConfig::SECTIONS
                .iter()
                .chain(&SECTIONS)
                .copied()
                .collect();
            return Err(ConfigError::Schema {
                file: source.to_string(),
                field: key.clone(),
                message: format!(
                    "unknown field `{key}`, expected one of {}",
                    known.join(", ")
                ),
            });
        }
        acquisition
            .check(rig.solver.time_step)
            .map_err(|e| invalid(format!("acquisition.{}", e.field), e.value, e.rule))?;
        node.check()
            .map_err(|(f, v, rule)| invalid(format!("node.{f}"), v.to_string(), rule))?;
        sensors
            .check(acquisition.sample_rate_hz)
            .map_err(|e| invalid(format!("sensors.{}", e.field), e.value, e.rule))?;
        Ok(Self {
            rig,
            acquisition,
            node,
            sensors,
            realism,
        })
    }

    /// Read and check a YAML file.
    pub fn from_file(path: &Path, overrides: &[(String, String)]) -> Result<Self, ConfigError> {
        RigSource::File(path).read(overrides, Self::from_yaml_str)
    }

    /// A built-in preset with overrides applied.
    pub fn preset(name: &str, overrides: &[(String, String)]) -> Result<Self, ConfigError> {
        RigSource::Preset(name).read(overrides, Self::from_yaml_str)
    }

    /// Either a preset name or a path to a YAML file: a name that is a
    /// built-in preset wins, anything else is read as a file.
    pub fn load(preset_or_path: &str, overrides: &[(String, String)]) -> Result<Self, ConfigError> {
        RigSource::named(preset_or_path).read(overrides, Self::from_yaml_str)
    }

    /// The acquisition of this set-up: its sensors on its rig, on the grid
    /// of the rig's time step and the acquisition section
    /// ([`Acquisition::from_config`]).
    pub fn acquisition(&self) -> Result<Acquisition, AcquisitionError> {
        let (acquisition, sensors) = (&self.acquisition, &self.sensors);
        Acquisition::from_config(self.rig.solver.time_step, acquisition, sensors, &self.rig)
    }

    /// The same sensors sample by sample, without blocks
    /// ([`SensorBank::new`]).
    pub fn sensor_bank(&self) -> Result<SensorBank, AcquisitionError> {
        let (acquisition, sensors) = (&self.acquisition, &self.sensors);
        SensorBank::new(self.rig.solver.time_step, acquisition, sensors, &self.rig)
    }

    /// The whole set-up as a YAML tree, in file layout (for listing
    /// parameters and `--print-config`).
    pub fn to_value(&self) -> serde_yaml::Value {
        // Serializing plain structs of numbers and bools cannot fail.
        serde_yaml::to_value(self).unwrap_or(serde_yaml::Value::Null)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotor_model::config::PRESETS;

    fn refused(key: &str, value: &str, field: &str) {
        let over = [(key.to_string(), value.to_string())];
        let msg = RigSetup::preset("defect", &over).unwrap_err().to_string();
        assert!(msg.contains(field), "{key}={value}: {msg}");
    }

    /// Each published bound is the one `check` applies to its own field:
    /// both ends taken, just outside refused naming that field.
    #[test]
    fn node_bounds_are_the_rules_of_their_fields() {
        let try_value = |field: &str, v: f64| {
            let over = [(format!("node.{field}"), format!("{v:?}"))];
            RigSetup::preset("defect", &over).map(|_| ())
        };
        for b in NodeConfig::BOUNDS {
            assert!(try_value(b.field, b.min).is_ok(), "{b:?}");
            assert!(try_value(b.field, b.max).is_ok(), "{b:?}");
            let below = if b.min > 0.0 { b.min * 0.999 } else { -1e-9 };
            for outside in [below, b.max * 1.001 + 1e-9] {
                let e = try_value(b.field, outside).unwrap_err().to_string();
                assert!(e.contains(&format!("node.{}", b.field)), "{outside}: {e}");
            }
        }
        assert_eq!(
            NodeConfig::bound("state_rate_hz").map(|b| b.max),
            Some(1000.0)
        );
        assert_eq!(NodeConfig::bound("on_blow_up"), None);
    }

    #[test]
    fn each_layer_refuses_its_own_bad_values() {
        refused(
            "acquisition.sample_rate_hz",
            "30000",
            "acquisition.sample_rate_hz",
        );
        refused(
            "acquisition.block_size",
            "1000000000",
            "acquisition.block_size",
        );
        refused("node.real_time_factor", "-1", "node.real_time_factor");
        refused("node.real_time_factor", "1e300", "node.real_time_factor");
        refused("node.tick_period_s", "1e-12", "node.tick_period_s");
        refused("node.status_period_s", "1e300", "node.status_period_s");
        refused("sensors.anti_alias.order", "40", "sensors.anti_alias.order");
        refused("bearing.rollers", "0", "bearing.rollers");
    }

    #[test]
    fn unknown_top_level_key_is_named() {
        let text = RigConfig::preset_text("defect").unwrap().to_string() + "\ngravty: 1.0\n";
        let msg = RigSetup::from_yaml_str(&text, "x.yaml", &[])
            .unwrap_err()
            .to_string();
        assert!(msg.contains("x.yaml") && msg.contains("gravty"), "{msg}");
        let text = RigConfig::preset_text("defect")
            .unwrap()
            .replace("block_size: 512", "block_size: 512\n  blok: 1");
        let msg = RigSetup::from_yaml_str(&text, "x.yaml", &[])
            .unwrap_err()
            .to_string();
        assert!(msg.contains("acquisition") && msg.contains("blok"), "{msg}");
    }

    #[test]
    fn round_trips_through_its_yaml_tree() {
        for name in PRESETS {
            let setup = RigSetup::preset(name, &[]).unwrap();
            let text = serde_yaml::to_string(&setup.to_value()).unwrap();
            assert_eq!(RigSetup::from_yaml_str(&text, "again", &[]).unwrap(), setup);
        }
    }
}
