//! A set's sensor chain: its [`Stage`]s in order, the step-rate ones
//! first, then the sample-rate ones, run on all the set's channels at once.

use std::sync::Arc;

use super::adc::{converter, offset, range_clip};
use super::environment::Environment;
use super::filter::{anti_alias, housing_resonance, iepe_high_pass};
use super::keyphasor::KeyphasorPulse;
use super::noise::white_noise;
use super::stage::{Rate, Row, Stage};
use crate::acquisition::AcquisitionError;
use crate::channels::{taps, ChannelSpec, Picks, Tap, MAX_CHANNELS};
use crate::config::{AcquisitionConfig, SensorKind, SensorsConfig};
use crate::grid::SampleGrid;
use crate::sets::SensorSet;
use rotor_model::config::RigConfig;
use rotor_model::sim::Observation;

/// What a chain does to one step's physical values before its stages,
/// knowing the whole observation and the plant's condition: the signal
/// environment of the housing accelerometers, the keyphasors' pulse former.
pub trait Front: std::fmt::Debug + Send + Sync {
    /// Turn the physical values of the step at `obs` on `rig` (in place).
    fn apply(&mut self, rig: &rotor_model::Rig, obs: &Observation, values: &mut [f64]);
    /// Back to rest (after a simulation reset); noise streams go on.
    fn reset(&mut self);
    /// A boxed copy (for `Clone` of the chains).
    fn clone_box(&self) -> Box<dyn Front>;
}

impl Clone for Box<dyn Front> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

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
    set: &'static SensorSet,
    channels: Arc<[ChannelSpec]>,
    /// What each channel reads ([`ChannelSpec::tap`]), in data order.
    taps: Vec<Tap>,
    /// The taps resolved on the supports of the rig last read (by its
    /// address, `picked_for`; 0: none yet, or reset since).
    picks: Picks,
    picked_for: usize,
    step_stages: Vec<Box<dyn Stage>>,
    sample_stages: Vec<Box<dyn Stage>>,
    step_primed: bool,
    sample_primed: bool,
    /// What comes before the stages: the signal environment (housing
    /// accelerometers of `realism: lab | engine`), the keyphasors' pulses.
    front: Option<Box<dyn Front>>,
}

/// Append a boxed `stage` to `stages` if there is one (a disabled stage is
/// `None`).
fn push_boxed(stages: &mut Vec<Box<dyn Stage>>, stage: Option<Box<dyn Stage>>) {
    stages.extend(stage);
}

/// Append `stage` to `stages` if there is one (a disabled stage is `None`).
fn push_stage<S: Stage + 'static>(stages: &mut Vec<Box<dyn Stage>>, stage: Option<S>) {
    if let Some(s) = stage {
        stages.push(Box::new(s));
    }
}

/// The sample grid of `time_step` and `acquisition`, with the configured
/// chain of every set of [`SensorSet::ALL`] (in its order) on `rig`'s
/// supports: what the node's acquisition and the offline bank are built
/// from, checked once.
///
/// # Errors
///
/// No grid ([`AcquisitionError::Grid`]), or a broken rule of
/// [`SensorsConfig::check`] ([`AcquisitionError::Sensors`]).
pub fn configured_chains(
    time_step: f64,
    acquisition: &AcquisitionConfig,
    sensors: &SensorsConfig,
    rig: &RigConfig,
) -> Result<(SampleGrid, Vec<SensorChain>), AcquisitionError> {
    let grid = acquisition.grid(time_step)?;
    sensors.check(grid.sample_rate_hz())?;
    let chains = SensorSet::ALL
        .iter()
        .map(|set| (set.chain)(set, set.channels_of(rig), sensors, &grid))
        .collect();
    Ok((grid, chains))
}

impl SensorChain {
    /// A chain of the given stages for `channels` of `set`, in order
    /// (every step-rate stage before every sample-rate stage). Each stage
    /// is handed one value per channel.
    pub fn with_stages(
        set: &'static SensorSet,
        channels: Vec<ChannelSpec>,
        stages: Vec<Box<dyn Stage>>,
    ) -> Result<Self, ChainError> {
        let mut chain = Self::ideal(set, channels);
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
    pub fn ideal(set: &'static SensorSet, channels: Vec<ChannelSpec>) -> Self {
        Self {
            set,
            taps: taps(&channels),
            picks: Picks::default(),
            picked_for: 0,
            channels: channels.into(),
            step_stages: Vec::new(),
            sample_stages: Vec::new(),
            step_primed: false,
            sample_primed: false,
            front: None,
        }
    }

    /// The ideal chain of `set`'s channels on `rig`.
    pub fn ideal_on(set: &'static SensorSet, rig: &RigConfig) -> Self {
        Self::ideal(set, set.channels_of(rig))
    }

    /// The chain `sensors` configures for `set` on `rig` and `grid` (the
    /// set's own [`SensorSet::chain`]).
    pub fn from_config(
        set: &'static SensorSet,
        rig: &RigConfig,
        sensors: &SensorsConfig,
        grid: &SampleGrid,
    ) -> Self {
        (set.chain)(set, set.channels_of(rig), sensors, grid)
    }

    /// The keyphasors (dimensionless pulses, [`super::keyphasor`]): the
    /// pulse former with `sensors.keyphasor`'s timing jitter, no stage, for
    /// both kinds of sensor.
    pub fn keyphasors(
        set: &'static SensorSet,
        channels: Vec<ChannelSpec>,
        sensors: &SensorsConfig,
        _grid: &SampleGrid,
    ) -> Self {
        let pulse = KeyphasorPulse::new(&channels, sensors.keyphasor.timing_jitter_s, sensors.seed);
        let mut chain = Self::ideal(set, channels);
        chain.front = Some(Box::new(pulse));
        chain
    }

    /// The housing accelerometers (output m/s²): at the step rate housing
    /// resonance → anti-alias; at the sample rate white noise → IEPE
    /// high-pass → ADC (through the sensitivity). Disabled stages are left
    /// out; `sensors.kind: ideal` leaves out all (the physical value).
    pub fn accelerometers(
        set: &'static SensorSet,
        channels: Vec<ChannelSpec>,
        sensors: &SensorsConfig,
        grid: &SampleGrid,
    ) -> Self {
        if sensors.kind == SensorKind::Ideal {
            return Self::ideal(set, channels);
        }
        let n = channels.len();
        let a = &sensors.accelerometers;
        let mut stages = Vec::new();
        push_boxed(
            &mut stages,
            housing_resonance(&a.housing_resonance, grid, n),
        );
        push_boxed(&mut stages, anti_alias(&sensors.anti_alias, grid, n));
        push_stage(
            &mut stages,
            white_noise(&a.noise, grid, sensors.seed, &channels),
        );
        push_boxed(&mut stages, iepe_high_pass(&a.high_pass, grid, n));
        push_stage(&mut stages, converter(&a.adc, a.sensitivity, n));
        let environment = sensors
            .environment
            .as_ref()
            .map(|e| Environment::new(e, grid, sensors.seed, &channels));
        let mut chain = Self::ordered(set, channels, stages);
        chain.front = environment.map(|e| Box::new(e) as Box<dyn Front>);
        chain
    }

    /// The set's physical values at `obs` ([`SensorSet::read`]), through
    /// the chain's front (if it has one), into `values`, before
    /// [`Self::feed`].
    #[inline]
    pub fn read(&mut self, rig: &rotor_model::Rig, obs: &Observation, values: &mut [f64]) {
        // A rig's supports are read-only, so its taps are resolved once
        // (again for another rig, or after a reset).
        let at = std::ptr::from_ref(rig) as usize;
        if at != self.picked_for {
            self.repick(rig, at);
        }
        (self.set.read)(&self.taps, &self.picks, obs, values);
        if let Some(f) = &mut self.front {
            f.apply(rig, obs, &mut values[..self.channels.len()]);
        }
    }

    /// The displacement probes (output m, the gap): at the step rate
    /// anti-alias; at the sample rate + gap → white noise → clip to the
    /// linear range; `sensors.kind: ideal` leaves out all (the physical
    /// value).
    pub fn probes(
        set: &'static SensorSet,
        channels: Vec<ChannelSpec>,
        sensors: &SensorsConfig,
        grid: &SampleGrid,
    ) -> Self {
        if sensors.kind == SensorKind::Ideal {
            return Self::ideal(set, channels);
        }
        let n = channels.len();
        let p = &sensors.probes;
        let mut stages = Vec::new();
        push_boxed(&mut stages, anti_alias(&sensors.anti_alias, grid, n));
        push_stage(&mut stages, Some(offset(p)));
        push_stage(
            &mut stages,
            white_noise(&p.noise, grid, sensors.seed, &channels),
        );
        push_stage(&mut stages, Some(range_clip(p, n)));
        Self::ordered(set, channels, stages)
    }

    /// A chain whose stages are in order by construction.
    fn ordered(
        set: &'static SensorSet,
        channels: Vec<ChannelSpec>,
        stages: Vec<Box<dyn Stage>>,
    ) -> Self {
        let (step_stages, sample_stages): (Vec<_>, Vec<_>) =
            stages.into_iter().partition(|s| s.rate() == Rate::Step);
        Self {
            step_stages,
            sample_stages,
            ..Self::ideal(set, channels)
        }
    }

    /// The set it serves.
    pub fn set(&self) -> &'static SensorSet {
        self.set
    }

    /// Its channels, in data order.
    pub fn channel_specs(&self) -> &Arc<[ChannelSpec]> {
        &self.channels
    }

    /// Its channel count.
    pub fn channels(&self) -> usize {
        self.channels.len()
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

    /// [`Self::feed`] on a run of consecutive steps at once: `rows` holds
    /// their physical values (as [`Self::read`] left them), `samples` the
    /// indices (ascending) of the rows that are sampling instants. Each
    /// stage runs over the whole run ([`Stage::process_rows`]), the
    /// step-rate ones on every row, the sample-rate ones on the sampling
    /// rows, which end up first, in order: the samples are
    /// `rows[..samples.len()]`, bit for bit those of [`Self::feed`] row by
    /// row.
    pub fn feed_rows(&mut self, rows: &mut [Row], samples: &[u8]) {
        let n = self.channels();
        if rows.is_empty() {
            return;
        }
        if !self.step_primed {
            self.prime(Rate::Step, &rows[0][..n]);
        }
        for stage in &mut self.step_stages {
            stage.process_rows(rows, n);
        }
        for (j, &r) in samples.iter().enumerate() {
            let r = usize::from(r);
            if r != j {
                rows[j] = rows[r];
            }
        }
        let Some(first) = rows[..samples.len()].first() else {
            return;
        };
        if !self.sample_primed {
            let first = *first;
            self.prime(Rate::Sample, &first[..n]);
        }
        for stage in &mut self.sample_stages {
            stage.process_rows(&mut rows[..samples.len()], n);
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

    /// Resolve the taps on `rig` (at address `at`).
    #[cold]
    fn repick(&mut self, rig: &rotor_model::Rig, at: usize) {
        self.picks = Picks::resolve(&self.taps, rig);
        self.picked_for = at;
    }

    /// Back to rest (after a simulation reset): the next values fed prime
    /// the stages again; noise streams go on where they were; clip counts
    /// are kept.
    pub fn reset(&mut self) {
        for stage in self.step_stages.iter_mut().chain(&mut self.sample_stages) {
            stage.reset();
        }
        if let Some(f) = &mut self.front {
            f.reset();
        }
        self.step_primed = false;
        self.sample_primed = false;
        self.picked_for = 0;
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
