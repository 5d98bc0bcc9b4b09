//! The offline reading of the sensors, sample by sample (`rotor-rig
//! envelope`, tests): both sets' chains of the acquisition, without the
//! blocks, with the samples of one instant as a [`SensorFrame`].

use super::chain::{configured_chains, SensorChain};
use crate::acquisition::AcquisitionError;
use crate::channels::{ChannelSpec, Location, Quantity, MAX_CHANNELS};
use crate::config::{AcquisitionConfig, SensorsConfig};
use crate::grid::SampleGrid;
use rotor_model::sim::{Observation, Simulation};
use rotor_model::Rig;

/// Every channel's sample at one output instant, by location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFrame {
    /// Simulated time of the sample, s (the observation's).
    pub time: f64,
    /// Housing accelerometers, m/s², `[support][axis]`.
    pub accel: [[f64; 2]; 3],
    /// Probes at the supports, m (the gap), `[support][axis]`.
    pub probe: [[f64; 2]; 3],
    /// Probes at the discs, m (the gap), `[disc][axis]` (LP, HP).
    pub disc: [[f64; 2]; 2],
}

/// Samples that hit the end of their range, per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ClipCounts {
    /// Accelerometers, `[support][axis]`.
    pub accel: [[u64; 2]; 3],
    /// Support probes, `[support][axis]`.
    pub probe: [[u64; 2]; 3],
    /// Disc probes, `[disc][axis]`.
    pub disc: [[u64; 2]; 2],
}

impl ClipCounts {
    /// All clipped samples.
    pub fn total(&self) -> u64 {
        self.accel
            .iter()
            .chain(&self.probe)
            .chain(&self.disc)
            .flatten()
            .sum()
    }
}

/// Where channel `c` goes in per-location arrays (`None`: nowhere, for a
/// location the arrays do not have).
fn slot<'a, T>(
    c: &ChannelSpec,
    accel: &'a mut [[T; 2]; 3],
    probe: &'a mut [[T; 2]; 3],
    disc: &'a mut [[T; 2]; 2],
) -> Option<&'a mut T> {
    let by_axis = match (c.quantity, c.location) {
        (Quantity::Acceleration, Location::Support(s)) => accel.get_mut(s)?,
        (Quantity::Displacement, Location::Support(s)) => probe.get_mut(s)?,
        (Quantity::Displacement, Location::Disc(d)) => &mut disc[d.index()],
        (Quantity::Acceleration, Location::Disc(_)) => return None,
    };
    Some(&mut by_axis[c.axis.index()])
}

/// Both sets' sensor chains, fed after every step, one frame per sample.
#[derive(Debug, Clone)]
pub struct SensorBank {
    displacement: SensorChain,
    acceleration: SensorChain,
    grid: SampleGrid,
    /// Pushes since the last sampling instant.
    phase: u64,
}

impl SensorBank {
    /// The chains of `sensors` on the grid of `time_step` and
    /// `acquisition.sample_rate_hz`.
    ///
    /// # Errors
    ///
    /// No grid ([`AcquisitionError::Grid`]), or a broken rule of
    /// [`SensorsConfig::check`] ([`AcquisitionError::Sensors`]).
    pub fn new(
        time_step: f64,
        acquisition: &AcquisitionConfig,
        sensors: &SensorsConfig,
    ) -> Result<Self, AcquisitionError> {
        let (grid, [displacement, acceleration]) =
            configured_chains(time_step, acquisition, sensors)?;
        Ok(Self {
            displacement,
            acceleration,
            grid,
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
        let mut displacement = [0.0; MAX_CHANNELS];
        let mut acceleration = [0.0; MAX_CHANNELS];
        for (chain, values) in [
            (&mut self.displacement, &mut displacement),
            (&mut self.acceleration, &mut acceleration),
        ] {
            if sampling || chain.uses_every_step() {
                let q = chain.quantity();
                q.physical_values(rig, &observation.state, &observation.accel, values);
                chain.apply_environment(observation, values);
                chain.feed(values, sampling);
            }
        }
        sampling.then(|| {
            let mut frame = SensorFrame {
                time: observation.time,
                accel: [[0.0; 2]; 3],
                probe: [[0.0; 2]; 3],
                disc: [[0.0; 2]; 2],
            };
            for (q, values) in [
                (Quantity::Displacement, &displacement),
                (Quantity::Acceleration, &acceleration),
            ] {
                for c in q.channels() {
                    let SensorFrame {
                        accel, probe, disc, ..
                    } = &mut frame;
                    if let Some(v) = slot(c, accel, probe, disc) {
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
        self.displacement.reset();
        self.acceleration.reset();
        self.phase = 0;
    }

    /// Samples clipped so far, per channel (zero for ideal chains).
    pub fn clipped(&self) -> ClipCounts {
        let mut counts = ClipCounts::default();
        for chain in [&self.displacement, &self.acceleration] {
            let q = chain.quantity();
            for c in q.channels() {
                let ClipCounts { accel, probe, disc } = &mut counts;
                if let Some(n) = slot(c, accel, probe, disc) {
                    *n = chain.clipped(c.data_index);
                }
            }
        }
        counts
    }
}
