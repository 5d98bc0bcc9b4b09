//! Reading a rig document: where it comes from (a preset or a file), its
//! top-level mapping with the `KEY=VALUE` overrides applied, and one
//! section of it, with the dotted field named on error.

use super::overrides::apply_override;
use super::{ConfigError, RigConfig, PRESETS};
use std::path::Path;

/// Where a rig file comes from: a built-in preset or a file. Every layer
/// that reads a whole or a part of a rig file resolves it here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RigSource<'a> {
    /// A built-in preset by name.
    Preset(&'a str),
    /// A YAML file.
    File(&'a Path),
}

impl<'a> RigSource<'a> {
    /// A preset name or a path: a name that is a built-in preset wins.
    pub fn named(preset_or_path: &'a str) -> Self {
        if PRESETS.contains(&preset_or_path) {
            RigSource::Preset(preset_or_path)
        } else {
            RigSource::File(Path::new(preset_or_path))
        }
    }

    /// Read the text and hand it, its name for messages and `overrides` to
    /// `parse` (`RigConfig::from_yaml_str`, or a loader of more sections).
    pub fn read<T>(
        self,
        overrides: &[(String, String)],
        parse: impl FnOnce(&str, &str, &[(String, String)]) -> Result<T, ConfigError>,
    ) -> Result<T, ConfigError> {
        match self {
            RigSource::Preset(name) => parse(
                RigConfig::preset_text(name)?,
                &format!("preset {name}"),
                overrides,
            ),
            RigSource::File(path) => {
                let file = path.display().to_string();
                let text = crate::input_file::read_input_file(path).map_err(|source| {
                    ConfigError::Read {
                        file: file.clone(),
                        source,
                    }
                })?;
                parse(&text, &file, overrides)
            }
        }
    }
}

/// Parse YAML text into its top-level mapping and apply `KEY=VALUE`
/// overrides (dotted paths into any section), so every layer's section is
/// overridden by the same rules before it is read.
pub fn parse_document(
    text: &str,
    source: &str,
    overrides: &[(String, String)],
) -> Result<serde_yaml::Mapping, ConfigError> {
    let mut value: serde_yaml::Value =
        serde_yaml::from_str(text).map_err(|e| ConfigError::Schema {
            file: source.to_string(),
            field: "(document)".to_string(),
            message: e.to_string(),
        })?;
    for (key, val) in overrides {
        apply_override(&mut value, key, val)?;
    }
    match value {
        serde_yaml::Value::Mapping(m) => Ok(m),
        _ => Err(ConfigError::Schema {
            file: source.to_string(),
            field: "(document)".to_string(),
            message: "a rig file is a mapping of sections".to_string(),
        }),
    }
}

/// Deserialize one section (or, with an empty `prefix`, a tree of
/// sections) of `source`, naming the dotted field on error.
pub fn deserialize_section<T: serde::de::DeserializeOwned>(
    value: serde_yaml::Value,
    source: &str,
    prefix: &str,
) -> Result<T, ConfigError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = match (prefix.is_empty(), path.as_str()) {
            (true, _) => path.clone(),
            (false, ".") => prefix.to_string(),
            (false, _) => format!("{prefix}.{path}"),
        };
        ConfigError::Schema {
            file: source.to_string(),
            field,
            message: e.inner().to_string(),
        }
    })
}
