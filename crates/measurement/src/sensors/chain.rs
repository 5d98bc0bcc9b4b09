//! A set's sensor chain: its [`Stage`]s in order, the step-rate ones
//! first, then the sample-rate ones, run on all the set's channels at once.

use super::adc::{converter, offset, range_clip};
use super::environment::Environment;
use super::filter::{anti_alias, housing_resonance, iepe_high_pass};
use super::noise::white_noise;
use super::stage::{Rate, Stage};
use crate::channels::{Quantity, MAX_CHANNELS};
use rotor_model::sim::Observation;

/// Channels of the acceleration set.
const ACCELEROMETERS: usize = Quantity::Acceleration.channel_count();
/// Channels of the displacement set.
const PROBES: usize = Quantity::Displacement.channel_count();
use crate::acquisition::AcquisitionError;
use crate::config::{AcquisitionConfig, SensorKind, SensorsConfig};
use crate::grid::SampleGrid;

/// A chain that cannot be built from the stages given.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ChainError {
    /// A step-rate stage after a sample-rate one (the values between
    /// sampling instants no longer exist there).
    #[error("stage {position} (`{kind}`) runs at the step rate after a sample-rate stage")]
    StepAfterSample {
        /// Its position in the list given.
        position: usize,
        /// Its kind.
        kind: &'static str,
    },
}

/// The chain of one set: what turns the physical values of its channels
/// (one per channel, in data order) into their samples.
///
/// It is fed every integration step that a stage needs
/// ([`Self::uses_every_step`]; an ideal chain needs the sampling instants
/// only) and runs its step-rate stages on every value fed and its
/// sample-rate stages at the sampling instants. Every stage starts in the
/// steady state of the first values it sees (no start-up transient).
#[derive(Debug, Clone)]
pub struct SensorChain {
    quantity: Quantity,
    step_stages: Vec<Box<dyn Stage>>,
    sample_stages: Vec<Box<dyn Stage>>,
    step_primed: bool,
    sample_primed: bool,
    /// The signal environment before the chain (housing accelerometers of
    /// `realism: lab | engine` only).
    environment: Option<Environment>,
}

/// Append `stage` to `stages` if there is one (a disabled stage is `None`).
fn push_stage<S: Stage + 'static>(stages: &mut Vec<Box<dyn Stage>>, stage: Option<S>) {
    if let Some(s) = stage {
        stages.push(Box::new(s));
    }
}

/// The sample grid of `time_step` and `acquisition`, with the configured
/// chains of both sets on it (displacement, acceleration): what the node's
/// acquisition and the offline bank are built from, checked once.
///
/// # Errors
///
/// No grid ([`AcquisitionError::Grid`]), or a broken rule of
/// [`SensorsConfig::check`] ([`AcquisitionError::Sensors`]).
pub fn configured_chains(
    time_step: f64,
    acquisition: &AcquisitionConfig,
    sensors: &SensorsConfig,
) -> Result<(SampleGrid, [SensorChain; 2]), AcquisitionError> {
    let grid = acquisition.grid(time_step)?;
    sensors.check(grid.sample_rate_hz())?;
    let chain = |q| SensorChain::from_config(q, sensors, &grid);
    let chains = [chain(Quantity::Displacement), chain(Quantity::Acceleration)];
    Ok((grid, chains))
}

impl SensorChain {
    /// A chain of the given stages for the channels of `quantity`, in
    /// order (every step-rate stage before every sample-rate stage). Each
    /// stage is handed one value per channel of the set.
    pub fn with_stages(
        quantity: Quantity,
        stages: Vec<Box<dyn Stage>>,
    ) -> Result<Self, ChainError> {
        let mut chain = Self {
            quantity,
            step_stages: Vec::new(),
            sample_stages: Vec::new(),
            step_primed: false,
            sample_primed: false,
            environment: None,
        };
        for (position, stage) in stages.into_iter().enumerate() {
            match stage.rate() {
                Rate::Step if !chain.sample_stages.is_empty() => {
                    return Err(ChainError::StepAfterSample {
                        position,
                        kind: stage.kind(),
                    })
                }
                Rate::Step => chain.step_stages.push(stage),
                Rate::Sample => chain.sample_stages.push(stage),
            }
        }
        Ok(chain)
    }

    /// No stage: every sample is the physical value at the instant.
    pub fn ideal(quantity: Quantity) -> Self {
        Self {
            quantity,
            step_stages: Vec::new(),
            sample_stages: Vec::new(),
            step_primed: false,
            sample_primed: false,
            environment: None,
        }
    }

    /// The chain of `sensors` for the set `quantity` on `grid`: ideal for
    /// `sensors.kind: ideal`, else [`Self::accelerometers`] or
    /// [`Self::probes`].
    pub fn from_config(quantity: Quantity, sensors: &SensorsConfig, grid: &SampleGrid) -> Self {
        match (sensors.kind, quantity) {
            (SensorKind::Ideal, _) => Self::ideal(quantity),
            (SensorKind::Realistic, Quantity::Acceleration) => Self::accelerometers(sensors, grid),
            (SensorKind::Realistic, Quantity::Displacement) => Self::probes(sensors, grid),
        }
    }

    /// The housing accelerometers (output m/s²): at the step rate housing
    /// resonance → anti-alias; at the sample rate white noise → IEPE
    /// high-pass → ADC (through the sensitivity). Disabled stages are left
    /// out.
    pub fn accelerometers(sensors: &SensorsConfig, grid: &SampleGrid) -> Self {
        let quantity = Quantity::Acceleration;
        let channels = quantity.channels();
        let n = channels.len();
        let a = &sensors.accelerometers;
        let mut stages = Vec::new();
        push_stage(
            &mut stages,
            housing_resonance::<ACCELEROMETERS>(&a.housing_resonance, grid),
        );
        push_stage(
            &mut stages,
            anti_alias::<ACCELEROMETERS>(&sensors.anti_alias, grid),
        );
        push_stage(
            &mut stages,
            white_noise(&a.noise, grid, sensors.seed, channels),
        );
        push_stage(
            &mut stages,
            iepe_high_pass::<ACCELEROMETERS>(&a.high_pass, grid),
        );
        push_stage(&mut stages, converter(&a.adc, a.sensitivity, n));
        let mut chain = Self::ordered(quantity, stages);
        chain.environment = sensors
            .environment
            .as_ref()
            .map(|e| Environment::new(e, grid, sensors.seed));
        chain
    }

    /// Apply the signal environment (if the chain has one) to the physical
    /// values of the step at `obs`, before [`Self::feed`].
    #[inline]
    pub fn apply_environment(&mut self, obs: &Observation, values: &mut [f64]) {
        if let Some(e) = &mut self.environment {
            e.apply(obs, values);
        }
    }

    /// The displacement probes (output m, the gap): at the step rate
    /// anti-alias; at the sample rate + gap → white noise → clip to the
    /// linear range.
    pub fn probes(sensors: &SensorsConfig, grid: &SampleGrid) -> Self {
        let quantity = Quantity::Displacement;
        let channels = quantity.channels();
        let n = channels.len();
        let p = &sensors.probes;
        let mut stages = Vec::new();
        push_stage(&mut stages, anti_alias::<PROBES>(&sensors.anti_alias, grid));
        push_stage(&mut stages, Some(offset(p)));
        push_stage(
            &mut stages,
            white_noise(&p.noise, grid, sensors.seed, channels),
        );
        push_stage(&mut stages, Some(range_clip(p, n)));
        Self::ordered(quantity, stages)
    }

    /// A chain whose stages are in order by construction.
    fn ordered(quantity: Quantity, stages: Vec<Box<dyn Stage>>) -> Self {
        let (step_stages, sample_stages): (Vec<_>, Vec<_>) =
            stages.into_iter().partition(|s| s.rate() == Rate::Step);
        Self {
            quantity,
            step_stages,
            sample_stages,
            step_primed: false,
            sample_primed: false,
            environment: None,
        }
    }

    /// The set it serves.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// Its channel count.
    pub fn channels(&self) -> usize {
        self.quantity.channel_count()
    }

    /// The stages, in order.
    pub fn stages(&self) -> impl Iterator<Item = &dyn Stage> {
        self.step_stages
            .iter()
            .chain(&self.sample_stages)
            .map(|s| s.as_ref())
    }

    /// Whether the values between sampling instants matter (a step-rate
    /// stage: yes). When they do not, feed the sampling instants only.
    pub fn uses_every_step(&self) -> bool {
        !self.step_stages.is_empty()
    }

    /// Feed the physical values of one step (one per channel; replaced by
    /// the samples when `sampling`, the step being a sampling instant, and
    /// by the step-rate stages' outputs otherwise).
    #[inline]
    pub fn feed(&mut self, values: &mut [f64], sampling: bool) {
        let values = &mut values[..self.channels()];
        if !self.step_primed {
            self.prime(Rate::Step, values);
        }
        for stage in &mut self.step_stages {
            stage.process(values);
        }
        if !sampling {
            return;
        }
        if !self.sample_primed {
            self.prime(Rate::Sample, values);
        }
        for stage in &mut self.sample_stages {
            stage.process(values);
        }
    }

    /// Prime the stages of `rate` with the values they are about to see
    /// first (a copy goes through their `prime`).
    #[cold]
    fn prime(&mut self, rate: Rate, values: &[f64]) {
        let mut steady = [0.0; MAX_CHANNELS];
        let steady = &mut steady[..values.len()];
        steady.copy_from_slice(values);
        let stages = match rate {
            Rate::Step => {
                self.step_primed = true;
                &mut self.step_stages
            }
            Rate::Sample => {
                self.sample_primed = true;
                &mut self.sample_stages
            }
        };
        for stage in stages {
            stage.prime(steady);
        }
    }

    /// Back to rest (after a simulation reset): the next values fed prime
    /// the stages again; noise streams go on where they were; clip counts
    /// are kept.
    pub fn reset(&mut self) {
        for stage in self.step_stages.iter_mut().chain(&mut self.sample_stages) {
            stage.reset();
        }
        if let Some(e) = &mut self.environment {
            e.reset();
        }
        self.step_primed = false;
        self.sample_primed = false;
    }

    /// Samples of channel `channel` that hit an end of a stage's range so
    /// far (always 0 for an ideal chain).
    pub fn clipped(&self, channel: usize) -> u64 {
        self.stages()
            .filter_map(|s| s.clipped())
            .map(|counts| counts.get(channel).copied().unwrap_or(0))
            .sum()
    }
}
