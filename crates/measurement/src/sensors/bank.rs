//! The offline reading of the sensors, sample by sample (`rotor-rig
//! envelope`, tests): every set's chain of the acquisition, without the
//! blocks, with the samples of one instant as a [`SensorFrame`].

use super::chain::{configured_chains, SensorChain};
use crate::acquisition::AcquisitionError;
use crate::channels::{ChannelSpec, Location, MAX_CHANNELS};
use crate::config::{AcquisitionConfig, SensorsConfig};
use crate::grid::SampleGrid;
use crate::sets::SensorSet;
use rotor_model::config::RigConfig;
use rotor_model::sim::{Observation, Simulation};
use rotor_model::{PerSupport, Rig};

/// Every channel's sample at one output instant, by location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFrame {
    /// Simulated time of the sample, s (the observation's).
    pub time: f64,
    /// Housing accelerometers, m/s², `[support][axis]` in support order.
    pub accel: PerSupport<[f64; 2]>,
    /// Probes at the supports, m (the gap), `[support][axis]`.
    pub probe: PerSupport<[f64; 2]>,
    /// Probes at the discs, m (the gap), `[disc][axis]` (LP, HP).
    pub disc: [[f64; 2]; 2],
    /// Keyphasor pulses, `[rotor]` (LP, HP).
    pub keyphasor: [f64; 2],
}

/// Samples that hit the end of their range, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ClipCounts {
    /// Accelerometers, `[support][axis]`.
    pub accel: PerSupport<[u64; 2]>,
    /// Support probes, `[support][axis]`.
    pub probe: PerSupport<[u64; 2]>,
    /// Disc probes, `[disc][axis]`.
    pub disc: [[u64; 2]; 2],
}

impl ClipCounts {
    /// All clipped samples.
    pub fn total(&self) -> u64 {
        self.accel
            .iter()
            .chain(self.probe.iter())
            .chain(&self.disc)
            .flatten()
            .sum()
    }
}

/// Per-location arrays of one kind of value (a frame's, clip counts').
struct Slots<'a, T> {
    accel: &'a mut PerSupport<[T; 2]>,
    probe: &'a mut PerSupport<[T; 2]>,
    disc: &'a mut [[T; 2]; 2],
    keyphasor: Option<&'a mut [T; 2]>,
}

impl<T> Slots<'_, T> {
    /// Where channel `c` of `set` goes (`None`: nowhere, for a place the
    /// arrays do not have).
    fn slot(&mut self, set: &SensorSet, c: &ChannelSpec) -> Option<&mut T> {
        let axis = c.axis.map(|a| a.index());
        match (c.location, axis) {
            (Location::Support(s), Some(a)) if set == SensorSet::ACCELERATION => {
                Some(&mut self.accel.get_mut(s)?[a])
            }
            (Location::Support(s), Some(a)) if set == SensorSet::DISPLACEMENT => {
                Some(&mut self.probe.get_mut(s)?[a])
            }
            (Location::Disc(d), Some(a)) if set == SensorSet::DISPLACEMENT => {
                Some(&mut self.disc[d.index()][a])
            }
            (Location::Shaft(d), None) if set == SensorSet::KEYPHASOR => {
                Some(&mut self.keyphasor.as_mut()?[d.index()])
            }
            _ => None,
        }
    }
}

/// Every set's sensor chain, fed after every step, one frame per sample.
#[derive(Debug, Clone)]
pub struct SensorBank {
    /// One per row of [`SensorSet::ALL`].
    chains: Vec<SensorChain>,
    grid: SampleGrid,
    /// Supports of the rig (the frames' per-support arrays' length).
    supports: usize,
    /// Pushes since the last sampling instant.
    phase: u64,
}

impl SensorBank {
    /// The chains of `sensors` on `rig`'s supports, on the grid of
    /// `time_step` and `acquisition.sample_rate_hz`.
    ///
    /// # Errors
    ///
    /// No grid ([`AcquisitionError::Grid`]), or a broken rule of
    /// [`SensorsConfig::check`] ([`AcquisitionError::Sensors`]).
    pub fn new(
        time_step: f64,
        acquisition: &AcquisitionConfig,
        sensors: &SensorsConfig,
        rig: &RigConfig,
    ) -> Result<Self, AcquisitionError> {
        let (grid, chains) = configured_chains(time_step, acquisition, sensors, rig)?;
        Ok(Self {
            chains,
            grid,
            supports: rig.supports.len(),
            phase: 0,
        })
    }

    /// The sample grid.
    pub fn grid(&self) -> SampleGrid {
        self.grid
    }

    /// Output rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.grid.sample_rate_hz()
    }

    /// Feed one step's observation, taken after the step: push n (from 1)
    /// is step boundary n, and every D-th push (boundaries D, 2D, … at
    /// t = 1/fs, 2/fs, … from a run started at 0) returns the frame. The
    /// accelerometers read `rig`'s support points in `observation.accel`,
    /// the probes `observation.state`. The chains see every step, ideal
    /// ones the sampling instants only.
    pub fn push(&mut self, observation: &Observation, rig: &Rig) -> Option<SensorFrame> {
        self.phase += 1;
        let sampling = self.phase == self.grid.decimation();
        if sampling {
            self.phase = 0;
        }
        let mut values = [[0.0; MAX_CHANNELS]; SensorSet::ALL.len()];
        for (chain, values) in self.chains.iter_mut().zip(&mut values) {
            if sampling || chain.uses_every_step() {
                chain.read(rig, observation, values);
                chain.feed(values, sampling);
            }
        }
        sampling.then(|| {
            let mut frame = SensorFrame {
                time: observation.time,
                accel: PerSupport::filled(self.supports, [0.0; 2]),
                probe: PerSupport::filled(self.supports, [0.0; 2]),
                disc: [[0.0; 2]; 2],
                keyphasor: [0.0; 2],
            };
            let SensorFrame {
                accel,
                probe,
                disc,
                keyphasor,
                ..
            } = &mut frame;
            let mut slots = Slots {
                accel,
                probe,
                disc,
                keyphasor: Some(keyphasor),
            };
            for (chain, values) in self.chains.iter().zip(&values) {
                for c in chain.channel_specs().iter() {
                    if let Some(v) = slots.slot(chain.set(), c) {
                        *v = values[c.data_index];
                    }
                }
            }
            frame
        })
    }

    /// [`Self::push`] of the simulation's present observation (one extra
    /// evaluation of the equations of motion; after `sim.step()`, feeding
    /// `sim.last_step_start()` avoids it but reads the instant one step
    /// earlier).
    pub fn sample(&mut self, sim: &Simulation) -> Option<SensorFrame> {
        self.push(&sim.observe(), sim.rig())
    }

    /// Reset every chain (after a simulation reset): the next push primes
    /// the filters again and starts a new sample count.
    pub fn reset(&mut self) {
        for chain in &mut self.chains {
            chain.reset();
        }
        self.phase = 0;
    }

    /// Samples clipped so far, per channel (zero for ideal chains).
    pub fn clipped(&self) -> ClipCounts {
        let mut counts = ClipCounts {
            accel: PerSupport::filled(self.supports, [0; 2]),
            probe: PerSupport::filled(self.supports, [0; 2]),
            disc: [[0; 2]; 2],
        };
        let ClipCounts { accel, probe, disc } = &mut counts;
        let mut slots = Slots {
            accel,
            probe,
            disc,
            keyphasor: None,
        };
        for chain in &self.chains {
            for c in chain.channel_specs().iter() {
                if let Some(n) = slots.slot(chain.set(), c) {
                    *n = chain.clipped(c.data_index);
                }
            }
        }
        counts
    }
}
