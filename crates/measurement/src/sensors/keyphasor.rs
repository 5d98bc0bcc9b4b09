//! The keyphasors (set `keyphasor`): one once-per-revolution pulse per
//! rotor, as an eddy-current probe facing a notch in the shaft gives it.
//!
//! The mark sits at rotor angle 0 (PHYSICS.md §1: the rotor's unwrapped
//! angle φ, which the drive starts at 0 at t = 0), so revolution n's pulse peaks at the instant tₙ where
//! φ(tₙ) = 2πn, moved by that pulse's timing jitter δₙ. The sample is a
//! triangle in angle, dimensionless:
//!
//! ```text
//! v = max(0, 1 − |φ − 2πn − ω·δₙ| / W),   n = round(φ / 2π),   W = 0.25 rad
//! ```
//!
//! (ω the rotor's speed at the sample, so ω·δₙ is the angle the rotor
//! turns in δₙ). Its flanks are straight, so the pulse time is read back
//! without bias by the two half-height crossings, each interpolated
//! linearly between the samples around it, averaged: exact at constant
//! speed while a flank spans more than two samples (ω < W·fs/2,
//! 3 200 rad/s at 25.6 kHz, above any speed a rig file allows), second
//! order in the angular acceleration during a ramp.
//!
//! The jitter δₙ is Gaussian, of RMS `sensors.keyphasor.timing_jitter_s`
//! (0 … 100 µs; 0 at `realism: paper`, 1 µs at `lab`, 3 µs at `engine`),
//! drawn once per pulse from the channel's own stream of `sensors.seed`
//! ([`crate::channels::KEYPHASOR_STREAMS`]), so it moves no other
//! channel's noise. A few µs is the order of the trigger jitter of a
//! proximity-probe keyphasor (probe noise over the notch's edge slope,
//! shaft runout at the notch); it is an assumed size, not a measured one.

use std::f64::consts::TAU;

use super::chain::Front;
use super::noise::Xoshiro256PlusPlus;
use crate::channels::{ChannelSpec, Disc, Location};
use rotor_model::sim::Observation;
use rotor_model::wide::Wide;

/// Half-width of the pulse, rad of shaft angle (a notch of about 14°).
pub const PULSE_HALF_WIDTH_RAD: f64 = 0.25;

/// Largest timing jitter a rig file may ask for, s RMS: far below a
/// revolution at any allowed speed, so pulses never swap or merge.
pub const MAX_TIMING_JITTER_S: f64 = 1.0e-4;

/// The pulse former of a keyphasor set: angles in, pulses out.
#[derive(Debug, Clone)]
pub struct KeyphasorPulse {
    jitter_s: f64,
    /// Each channel's rotor (`None`: not a keyphasor, its samples are NaN
    /// and refused).
    rotors: Vec<Option<Disc>>,
    streams: Vec<Xoshiro256PlusPlus>,
    /// Per channel: the revolution of the pulse being formed and its
    /// timing offset, s.
    pulse: Vec<Option<(f64, f64)>>,
    /// AVX2 when the processor has it: the rounding to a revolution is
    /// then an instruction instead of a call (the same result).
    wide: Wide,
}

impl KeyphasorPulse {
    /// For `channels` (keyphasors: each at a shaft), jitter of RMS
    /// `jitter_s` on each channel's stream of `seed`.
    pub fn new(channels: &[ChannelSpec], jitter_s: f64, seed: u64) -> Self {
        Self {
            jitter_s,
            rotors: channels
                .iter()
                .map(|c| match c.location {
                    Location::Shaft(d) => Some(d),
                    Location::Disc(_) | Location::Support(_) => None,
                })
                .collect(),
            streams: channels
                .iter()
                .map(|c| Xoshiro256PlusPlus::stream(seed, c.noise_stream))
                .collect(),
            pulse: vec![None; channels.len()],
            wide: Wide::detect(),
        }
    }
}

impl Front for KeyphasorPulse {
    fn apply(&mut self, _rig: &rotor_model::Rig, obs: &Observation, values: &mut [f64]) {
        let wide = self.wide;
        wide.run(move || self.pulses(obs, values));
    }

    fn reset(&mut self) {
        self.pulse.fill(None);
    }

    fn clone_box(&self) -> Box<dyn Front> {
        Box::new(self.clone())
    }
}

impl KeyphasorPulse {
    /// The pulses of the angles `values` at `obs`, in place.
    #[inline(always)]
    fn pulses(&mut self, obs: &Observation, values: &mut [f64]) {
        for (c, v) in values.iter_mut().enumerate().take(self.rotors.len()) {
            let angle = *v;
            let speed = match self.rotors[c] {
                Some(Disc::Lp) => obs.drive.lp.speed,
                Some(Disc::Hp) => obs.drive.hp.speed,
                None => {
                    *v = f64::NAN;
                    continue;
                }
            };
            let revolution = (angle / TAU).round();
            let offset = match self.pulse[c] {
                Some((n, offset)) if n == revolution => offset,
                _ => {
                    let offset = if self.jitter_s > 0.0 {
                        self.jitter_s * self.streams[c].standard_normal()
                    } else {
                        0.0
                    };
                    self.pulse[c] = Some((revolution, offset));
                    offset
                }
            };
            let from_mark = angle - TAU * revolution - speed * offset;
            *v = (1.0 - from_mark.abs() / PULSE_HALF_WIDTH_RAD).max(0.0);
        }
    }
}
