//! Rig resolution: the rig a scenario runs on (its `rig:` relative to its
//! file, or a default), with its `set:` overrides and any others.

use crate::{Scenario, ScenarioError};
use rotor_model::config::{ConfigError, RigConfig, PRESETS};
use std::path::Path;

impl Scenario {
    /// The physics of the rig the scenario names (`rig:`, relative to the
    /// scenario's folder), or else `default_rig`, with the scenario's `set:`
    /// overrides and then `extra`. A refusal names the line of `rig:` or of
    /// the offending `set:` entry.
    pub fn rig_config(
        &self,
        default_rig: &str,
        extra: &[(String, String)],
    ) -> Result<RigConfig, ScenarioError> {
        self.rig_with(default_rig, extra, RigConfig::load)
    }

    /// [`Self::rig_config`] with any loader of a preset name or path and
    /// overrides (e.g. one that reads the whole rig file, sensors and all).
    pub fn rig_with<T>(
        &self,
        default_rig: &str,
        extra: &[(String, String)],
        load: impl FnOnce(&str, &[(String, String)]) -> Result<T, ConfigError>,
    ) -> Result<T, ScenarioError> {
        let mut overrides = self.set.clone();
        overrides.extend_from_slice(extra);
        let (name, line) = match &self.rig {
            Some(r) => (r.as_str(), self.rig_line),
            None => (default_rig, 1),
        };
        let resolved = if PRESETS.contains(&name) || self.rig.is_none() {
            name.to_string()
        } else {
            match &self.base_dir {
                Some(dir) if Path::new(name).is_relative() => dir.join(name).display().to_string(),
                _ => name.to_string(),
            }
        };
        load(&resolved, &overrides).map_err(|source| {
            let line = match &source {
                ConfigError::Override { key, .. } => self
                    .set
                    .iter()
                    .position(|(k, _)| k == key)
                    .map_or(line, |i| self.set_lines[i]),
                _ => line,
            };
            ScenarioError::Rig {
                file: self.source.clone(),
                line,
                source: Box::new(source),
            }
        })
    }
}
