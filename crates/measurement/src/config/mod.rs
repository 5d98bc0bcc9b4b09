//! The sections of a rig file that measurement owns: `acquisition:` (the
//! published sample grid) and `sensors:` (the sensor chains).

use crate::grid::{GridError, SampleGrid};
use serde::{Deserialize, Serialize};

mod environment;
mod sensors;

pub use environment::{
    EnvironmentConfig, EnvironmentError, FlowNoiseConfig, HumConfig, ModeConfig, PathConfig,
    Realism, RotorName, ToneConfig, MAX_HUM_HARMONICS, MAX_MODES, MAX_TONES,
};

pub use sensors::{
    AccelerometerConfig, AdcConfig, AntiAliasConfig, HighPassConfig, KeyphasorConfig, NoiseConfig,
    ProbeConfig, ResonanceConfig, SensorConfigError, SensorKind, SensorsConfig, STANDARD_GRAVITY,
};

/// Sampling of the published signals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AcquisitionConfig {
    /// Output sample rate, Hz; the step rate 1/time_step must be a whole
    /// multiple of it.
    pub sample_rate_hz: f64,
    /// Samples per channel in one published block.
    pub block_size: u32,
}

impl Default for AcquisitionConfig {
    fn default() -> Self {
        Self {
            sample_rate_hz: 25_600.0,
            block_size: 512,
        }
    }
}

/// A broken rule of the `acquisition` section: (field, value, rule).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("acquisition.{field} = {value}: {rule}")]
pub struct AcquisitionConfigError {
    /// Field within the section.
    pub field: &'static str,
    /// The value, as text.
    pub value: String,
    /// The rule.
    pub rule: String,
}

impl AcquisitionConfig {
    /// Most samples per channel in one block: 2^20 (a block of the 10
    /// displacement channels is then 80 MiB; a larger one could not be
    /// served, nor published in one message).
    pub const MAX_BLOCK_SIZE: u32 = 1 << 20;

    /// The sample grid of this section on integration step `time_step` (s).
    pub fn grid(&self, time_step: f64) -> Result<SampleGrid, GridError> {
        SampleGrid::new(time_step, self.sample_rate_hz)
    }

    /// Check the section against the integration step `time_step` (s): the
    /// grid exists ([`Self::grid`]) and the block size is in range.
    pub fn check(&self, time_step: f64) -> Result<(), AcquisitionConfigError> {
        if let Err(e) = self.grid(time_step) {
            return Err(AcquisitionConfigError {
                field: "sample_rate_hz",
                value: self.sample_rate_hz.to_string(),
                rule: e.to_string(),
            });
        }
        if self.block_size == 0 || self.block_size > Self::MAX_BLOCK_SIZE {
            return Err(AcquisitionConfigError {
                field: "block_size",
                value: self.block_size.to_string(),
                rule: format!("must lie in [1, {}]", Self::MAX_BLOCK_SIZE),
            });
        }
        Ok(())
    }
}
