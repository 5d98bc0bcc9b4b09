//! The rig's parameters: serde structs read from the YAML files in `config/`,
//! validated on load (PHYSICS.md §6 gives the two presets).
//!
//! Every struct denies unknown keys, so a misspelt key is an error rather
//! than a silently ignored default.

mod document;
mod overrides;
mod validate;

pub use document::{deserialize_section, parse_document, RigSource};
pub use overrides::apply_override;

use crate::positions::{OtherKey, Positioned, PositionedVisitor};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The built-in `defect` preset (the same text as `config/defect.yaml`).
pub const BUILTIN_DEFECT: &str = include_str!("../../../../config/defect.yaml");
/// The built-in `sfd` preset (the same text as `config/sfd.yaml`).
pub const BUILTIN_SFD: &str = include_str!("../../../../config/sfd.yaml");

/// Names of the built-in presets.
pub const PRESETS: [&str; 2] = ["defect", "sfd"];

/// A configuration problem, naming the source, the field and the rule.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The YAML did not parse or did not match the schema.
    #[error("{file}: field `{field}`: {message}")]
    Schema {
        /// The file (or preset) name.
        file: String,
        /// Dotted path of the field, as far as the parser got.
        field: String,
        /// What the parser said.
        message: String,
    },
    /// A value broke a physical rule.
    #[error("{file}: field `{field}` = {value}: {rule}")]
    Invalid {
        /// The file (or preset) name.
        file: String,
        /// Dotted path of the field.
        field: String,
        /// The offending value, as text.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A `--set KEY=VALUE` override could not be applied.
    #[error("override `{key}`: {message}")]
    Override {
        /// The dotted key.
        key: String,
        /// Why it failed.
        message: String,
    },
    /// No preset of that name.
    #[error("unknown preset `{name}` (known: defect, sfd)")]
    UnknownPreset {
        /// The name asked for.
        name: String,
    },
}

/// Mass properties of one rigid rotor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorParams {
    /// Mass, kg.
    pub mass: f64,
    /// Diametral moment of inertia Jd, kg·m².
    pub diametral_inertia: f64,
    /// Polar moment of inertia Jp, kg·m².
    pub polar_inertia: f64,
}

/// Both rotors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rotors {
    /// Low-pressure rotor.
    pub lp: RotorParams,
    /// High-pressure rotor.
    pub hp: RotorParams,
}

/// Axial distances from the disc centres (PHYSICS.md §1), m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// LP disc to support 1 (LP front).
    pub l1: f64,
    /// LP disc to support 2 (LP rear).
    pub l2: f64,
    /// HP disc to support 3 (HP front).
    pub l3: f64,
    /// HP disc to the inter-shaft bearing (outer ring).
    pub l4: f64,
    /// LP disc to the inter-shaft bearing (inner ring).
    pub l5: f64,
}

/// A linear elastic support to ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportParams {
    /// Stiffness, N/m.
    pub stiffness: f64,
    /// Viscous damping, N·s/m.
    pub damping: f64,
    /// Signed axial position from its rotor's disc centre, m: only for a
    /// position whose place the geometry does not give
    /// ([`crate::positions::SupportPosition::axial_from_geometry`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial: Option<f64>,
}

/// The supports, by position (PHYSICS.md §1: `lp_front`, `lp_rear`,
/// `hp_front` in the presets).
pub type Supports = Positioned<SupportParams>;

/// Mass eccentricities, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unbalance {
    /// LP eccentricity e1.
    pub lp_eccentricity: f64,
    /// HP eccentricity e2.
    pub hp_eccentricity: f64,
}

/// Speeds and their limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// λ = ω2/ω1.
    pub speed_ratio: f64,
    /// LP speed held from the start, rad/s.
    pub initial_lp_speed: f64,
    /// Largest LP speed a command may ask for, rad/s.
    pub max_lp_speed: f64,
    /// Largest ramp rate a command may ask for, rad/s².
    pub max_ramp_rate: f64,
    /// Largest speed ratio λ a command may ask for (bounds the HP speed).
    #[serde(default = "default_max_speed_ratio")]
    pub max_speed_ratio: f64,
    /// Relative RMS of a small random fluctuation of both rotors' speeds
    /// (0: none, as in the papers; README "Realism levels").
    #[serde(default)]
    pub speed_fluctuation: f64,
    /// Seed of that fluctuation.
    #[serde(default)]
    pub speed_fluctuation_seed: u64,
}

fn default_max_speed_ratio() -> f64 {
    2.0
}

/// The inter-shaft cylindrical roller bearing (PHYSICS.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingParams {
    /// Number of rollers Nb.
    pub rollers: u32,
    /// Inner race radius ri, m.
    pub inner_radius: f64,
    /// Outer race radius ro, m.
    pub outer_radius: f64,
    /// Hertz contact stiffness Kb, N/m^n.
    pub contact_stiffness: f64,
    /// Contact exponent n (10/9 for line contact).
    pub exponent: f64,
    /// Radial clearance δ0, m.
    pub clearance: f64,
    /// Random cage slip: the relative RMS deviation of the cage's speed
    /// over the inner ring from rolling without slip (0: none, as in the
    /// papers; PHYSICS.md §3).
    #[serde(default)]
    pub slip: f64,
    /// Correlation time τ of the slip (Ornstein–Uhlenbeck), s.
    #[serde(default = "default_slip_correlation_time")]
    pub slip_correlation_time: f64,
    /// Seed of the slip's random stream.
    #[serde(default)]
    pub slip_seed: u64,
    /// Mean slip of the unloaded bearing: the fraction by which the cage
    /// rolls slower over the inner ring than without slip, under no load
    /// (0: none, as in the papers). It falls with the load as
    /// s̄ = s̄0·F0/(F0 + F) (PHYSICS.md §3, "Slip").
    #[serde(default)]
    pub mean_slip: f64,
    /// F0: the bearing load at which the mean slip is half its unloaded
    /// value, N.
    #[serde(default = "default_mean_slip_load")]
    pub mean_slip_load: f64,
}

fn default_mean_slip_load() -> f64 {
    500.0
}

fn default_slip_correlation_time() -> f64 {
    0.02
}

/// Where a local defect sits (PHYSICS.md §3): on the inner ring (it turns
/// with the LP rotor), on the outer ring (it turns with the HP rotor) or on
/// roller 1's surface (it meets both races).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DefectLocation {
    /// On the inner raceway (the LP shaft's ring).
    #[default]
    Inner,
    /// On the outer raceway (the HP shaft's ring).
    Outer,
    /// On the surface of roller 1.
    Roller,
}

impl DefectLocation {
    /// Every location, in message-code order.
    pub const ALL: [DefectLocation; 3] = [Self::Inner, Self::Outer, Self::Roller];

    /// The name used in rig files and messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Inner => "inner",
            Self::Outer => "outer",
            Self::Roller => "roller",
        }
    }

    /// The code of `rotor_rig_msgs` (`LOCATION_INNER` = 0, `LOCATION_OUTER`
    /// = 1, `LOCATION_ROLLER` = 2).
    pub fn code(self) -> u8 {
        match self {
            Self::Inner => 0,
            Self::Outer => 1,
            Self::Roller => 2,
        }
    }

    /// The location of a message code, if it is one.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(usize::from(code)).copied()
    }
}

/// A local defect of the inter-shaft bearing (PHYSICS.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefectParams {
    /// Whether the defect is there at all.
    pub present: bool,
    /// Depth δe, m.
    pub depth: f64,
    /// Arc length le, m.
    pub length: f64,
    /// Initial angle φe of the leading edge, rad (on the ring it sits on;
    /// for a roller defect, the spot's angle on the roller from the
    /// outward radial direction).
    pub initial_angle: f64,
    /// Which surface carries it (inner when left out).
    #[serde(default)]
    pub location: DefectLocation,
    /// 0 (when left out): a local groove or spot. N > 0: a distributed
    /// defect instead, waviness of N waves around the surface, peak-to-peak
    /// `depth` (`length` is then not used).
    #[serde(default)]
    pub waviness: u32,
}

/// One squeeze film damper (PHYSICS.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SfdParams {
    /// Whether the damper is switched on.
    pub enabled: bool,
    /// Journal radius R, m.
    pub journal_radius: f64,
    /// Land length L, m.
    pub land_length: f64,
    /// Radial clearance cl, m.
    pub clearance: f64,
    /// Oil viscosity μ, Pa·s.
    pub viscosity: f64,
}

/// What happens when a journal reaches its damper wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallParams {
    /// Eccentricity ratio past which the film is no longer evaluated and a
    /// stiff contact acts instead (0 < limit < 1).
    pub eccentricity_limit: f64,
    /// Radial stiffness of that contact, N/m.
    pub contact_stiffness: f64,
}

/// The dampers, one at each support position, and their wall treatment.
/// In a rig file a mapping of the positions' names and `wall`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dampers {
    /// The damper of each support, in support order.
    pub at: Positioned<SfdParams>,
    /// Contact with the damper wall.
    pub wall: WallParams,
}

impl Dampers {
    /// The dampers in support order.
    pub fn by_support(&self) -> impl Iterator<Item = &SfdParams> {
        self.at.values()
    }

    /// Mutable access in support order.
    pub fn by_support_mut(&mut self) -> impl Iterator<Item = &mut SfdParams> {
        self.at.values_mut()
    }
}

impl std::ops::Index<&str> for Dampers {
    type Output = SfdParams;
    /// The damper at a position the rig must have (see
    /// [`Positioned`]'s `Index`).
    fn index(&self, name: &str) -> &SfdParams {
        &self.at[name]
    }
}

impl std::ops::IndexMut<&str> for Dampers {
    fn index_mut(&mut self, name: &str) -> &mut SfdParams {
        &mut self.at[name]
    }
}

impl Serialize for Dampers {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.at.len() + 1))?;
        for (p, v) in self.at.iter() {
            m.serialize_entry(p.name, v)?;
        }
        m.serialize_entry("wall", &self.wall)?;
        m.end()
    }
}

/// `dampers.wall` beside the positions.
struct WallKey(Option<WallParams>);

impl<'de> OtherKey<'de> for WallKey {
    fn take<A: serde::de::MapAccess<'de>>(
        &mut self,
        key: &str,
        map: &mut A,
    ) -> Result<bool, A::Error> {
        if key != "wall" {
            return Ok(false);
        }
        self.0 = Some(map.next_value()?);
        Ok(true)
    }
    fn names(&self) -> &'static str {
        ", and wall"
    }
}

impl<'de> Deserialize<'de> for Dampers {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (at, wall) = d.deserialize_map(PositionedVisitor {
            other: WallKey(None),
            marker: std::marker::PhantomData,
        })?;
        let wall = wall
            .0
            .ok_or_else(|| serde::de::Error::missing_field("wall"))?;
        Ok(Dampers { at, wall })
    }
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverParams {
    /// Fixed RK4 step, s.
    pub time_step: f64,
}

/// The whole rig's physics: the top-level sections of a rig file that
/// this crate owns. A rig file may hold further sections (`acquisition`,
/// `sensors`, `node`), owned by the crates downstream; the loaders here
/// leave them to those ([`RigConfig::take_from`] removes this crate's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigConfig {
    /// Mass properties.
    pub rotors: Rotors,
    /// Axial distances.
    pub geometry: Geometry,
    /// Elastic supports.
    pub supports: Supports,
    /// Mass unbalance.
    pub unbalance: Unbalance,
    /// Speeds.
    pub drive: Drive,
    /// Inter-shaft bearing.
    pub bearing: BearingParams,
    /// The bearing's (first) local defect.
    pub defect: DefectParams,
    /// Further local defects, present at once with `defect` (any
    /// locations; absent from the presets).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub defects: Vec<DefectParams>,
    /// Squeeze film dampers.
    pub dampers: Dampers,
    /// Gravitational acceleration, m/s² (acts along −y).
    pub gravity: f64,
    /// Integrator.
    pub solver: SolverParams,
}

impl RigConfig {
    /// The top-level keys this crate owns, in file order.
    pub const SECTIONS: [&'static str; 11] = [
        "rotors",
        "geometry",
        "supports",
        "unbalance",
        "drive",
        "bearing",
        "defect",
        "defects",
        "dampers",
        "gravity",
        "solver",
    ];

    /// Parse YAML text, apply `KEY=VALUE` overrides, take this crate's
    /// sections and validate them. The other sections of the text are
    /// ignored here (`rotor_session::RigSetup` reads and checks them).
    /// `source` names the text in messages (a path or `preset NAME`).
    pub fn from_yaml_str(
        text: &str,
        source: &str,
        overrides: &[(String, String)],
    ) -> Result<Self, ConfigError> {
        let mut doc = parse_document(text, source, overrides)?;
        Self::take_from(&mut doc, source)
    }

    /// Remove this crate's sections from a parsed document and deserialize
    /// and validate them; what is left belongs to other layers.
    pub fn take_from(doc: &mut serde_yaml::Mapping, source: &str) -> Result<Self, ConfigError> {
        let mut own = serde_yaml::Mapping::new();
        for key in Self::SECTIONS {
            if let Some(v) = doc.remove(key) {
                own.insert(serde_yaml::Value::String(key.to_string()), v);
            }
        }
        Self::from_value(serde_yaml::Value::Mapping(own), source)
    }

    /// Deserialize an already parsed tree of this crate's sections, then
    /// validate.
    pub fn from_value(value: serde_yaml::Value, source: &str) -> Result<Self, ConfigError> {
        let config: RigConfig = deserialize_section(value, source, "")?;
        config.validate(source)?;
        Ok(config)
    }

    /// Read and validate a YAML file.
    pub fn from_file(path: &Path, overrides: &[(String, String)]) -> Result<Self, ConfigError> {
        RigSource::File(path).read(overrides, Self::from_yaml_str)
    }

    /// The YAML text of a built-in preset.
    pub fn preset_text(name: &str) -> Result<&'static str, ConfigError> {
        match name {
            "defect" => Ok(BUILTIN_DEFECT),
            "sfd" => Ok(BUILTIN_SFD),
            _ => Err(ConfigError::UnknownPreset {
                name: name.to_string(),
            }),
        }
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

    /// Switch dampers on by their command-line names (`lp-front` …).
    pub fn enable_dampers(&mut self, names: &[String]) -> Result<(), ConfigError> {
        for name in names {
            let known: Vec<String> = self.supports.positions().map(|p| p.cli_name()).collect();
            let index =
                known
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| ConfigError::Override {
                        key: "--sfd".to_string(),
                        message: format!(
                            "unknown damper `{name}` (this rig's: {})",
                            known.join(", ")
                        ),
                    })?;
            if let Some(d) = self.dampers.by_support_mut().nth(index) {
                d.enabled = true;
            }
        }
        Ok(())
    }

    /// The configuration as a YAML tree (for listing parameters).
    pub fn to_value(&self) -> serde_yaml::Value {
        // Serializing plain structs of numbers and bools cannot fail.
        serde_yaml::to_value(self).unwrap_or(serde_yaml::Value::Null)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_carry_the_physics_md_values() {
        let d = RigConfig::preset("defect", &[]).unwrap();
        assert_eq!(d.supports["lp_front"].stiffness, 6.0e7);
        assert_eq!(d.bearing.rollers, 8);
        assert_eq!(d.bearing.contact_stiffness, 1.0e8);
        assert_eq!(d.bearing.clearance, 1.0e-6);
        assert_eq!(d.drive.speed_ratio, 1.28);
        assert_eq!(d.unbalance.lp_eccentricity, 1.2e-6);
        assert!(d.defect.present);
        assert_eq!(d.defect.depth, 20e-6);
        let s = RigConfig::preset("sfd", &[]).unwrap();
        assert_eq!(s.bearing.rollers, 34);
        assert_eq!(s.bearing.contact_stiffness, 1.0e9);
        assert_eq!(s.bearing.clearance, 30e-6);
        assert_eq!(s.supports["hp_front"].damping, 690.0);
        assert_eq!(s.dampers["hp_front"].journal_radius, 0.119);
        assert!((s.bearing.exponent - 10.0 / 9.0).abs() < 1e-15);
        for cfg in [&d, &s] {
            assert_eq!(cfg.rotors.lp.mass, 97.37);
            assert_eq!(cfg.rotors.hp.polar_inertia, 4.0119);
            assert_eq!(cfg.geometry.l5, 1.0127);
            assert_eq!(cfg.gravity, 9.8);
        }
    }

    #[test]
    fn shipped_files_equal_builtin_presets() {
        for name in PRESETS {
            let path =
                Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../config/{name}.yaml"));
            let from_file = RigConfig::from_file(&path, &[]).unwrap();
            assert_eq!(from_file, RigConfig::preset(name, &[]).unwrap());
        }
    }

    #[test]
    fn nested_unknown_key_names_its_path() {
        let text = BUILTIN_DEFECT.replace("rollers: 8", "rollers: 8\n  roolers: 9");
        let msg = RigConfig::from_yaml_str(&text, "x.yaml", &[])
            .unwrap_err()
            .to_string();
        assert!(msg.contains("bearing") && msg.contains("roolers"), "{msg}");
    }

    #[test]
    fn override_by_dotted_path() {
        let over = [("supports.lp_front.damping".to_string(), "1000".to_string())];
        let cfg = RigConfig::preset("defect", &over).unwrap();
        assert_eq!(cfg.supports["lp_front"].damping, 1000.0);
        let bad = [("supports.lp_frnt.damping".to_string(), "1".to_string())];
        assert!(RigConfig::preset("defect", &bad).is_err());
    }

    #[test]
    fn enable_dampers_by_name() {
        let mut cfg = RigConfig::preset("sfd", &[]).unwrap();
        cfg.enable_dampers(&["hp-front".to_string()]).unwrap();
        assert!(cfg.dampers["hp_front"].enabled && !cfg.dampers["lp_front"].enabled);
        assert!(cfg.enable_dampers(&["middle".to_string()]).is_err());
    }
}
