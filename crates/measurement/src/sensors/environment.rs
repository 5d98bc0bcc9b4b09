//! The signal environment of `realism: lab | engine`
//! ([`crate::config::EnvironmentConfig`]), applied to the housing
//! accelerometers' physical values at every step, before their sensor
//! chain. For each housing and axis c:
//!
//! ```text
//! u_c = gain·(a_c + n_b) + tones_c + flow_c        y_c = path_c(u_c) + hum_c
//! ```
//!
//! a_c the bearing's acceleration there; n_b the healthy bearing's own
//! broadband noise (one source, in proportion to the contact load and to
//! the surfaces' roughness relative to new, `Rig::bearing_roughness`); the
//! tones, at orders of the rotor angles with shaft-rate sidebands and a
//! random amplitude and phase modulation shared by all channels, reach
//! each channel with a gain and a phase of its own; the flow noise
//! (coloured, independent per channel) passes the casing's modes as the
//! bearing's signal does, so a resonance band gains no SNR from them; the
//! paths differ per channel (seeded scatter of the modes); the hum has a
//! phase per channel and harmonic, added at the cable.

use super::chain::Front;
use super::filter::Biquad;
use super::noise::Xoshiro256PlusPlus;
use super::transfer_path::{ChannelPath, Section};
use crate::channels::{ChannelSpec, MAX_CHANNELS};
use crate::config::{EnvironmentConfig, ModeConfig, RotorName};
use crate::grid::SampleGrid;
use rotor_model::sim::Observation;
use std::f64::consts::TAU;

/// The environment's streams of `sensors.seed` shared by all channels:
/// the bearing noise's and the tones' modulations (each channel's flow
/// noise has the stream of its position, `PositionStreams::flow`).
const BEARING_STREAM: u64 = 70;
const TONE_STREAM: u64 = 71;

/// The key of the seeded constants shared by all channels (the tones'
/// sideband phases, and the tone and hum phases of the first
/// [`SHARED_KEYS`] keys, drawn in that order).
const SHARED_KEY: u64 = 6;
/// Channels of a key below this draw their tone and hum phases from the
/// shared constants, in key order (the presets' six housing channels);
/// others from their own key's stream, so that adding a position changes
/// no other channel's constants.
const SHARED_KEYS: usize = 6;
/// Keys of a channel's own tone and hum constants start here (past every
/// scatter key).
const OWN_PHASE_KEY_BASE: u64 = 1000;
/// A channel that is no housing of the position table (none is) keys its
/// constants and flow noise past every position's.
const UNPLACED_BASE: u64 = 2000;

/// The contact load at which the bearing noise has its configured density, N.
const BEARING_NOISE_LOAD: f64 = 1_000.0;

/// A SplitMix64 stream for the seeded constants (scatter, phases).
struct Constants(u64);

impl Constants {
    fn new(seed: u64, channel: u64) -> Self {
        Self(seed ^ (channel + 1).wrapping_mul(0xa076_1d64_78bd_642f))
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
}

/// One tone's random modulation: a(t) and p(t), Ornstein–Uhlenbeck of RMS
/// `jitter`, and its shaft-rate modulation's phase β.
#[derive(Debug, Clone)]
struct ToneState {
    amplitude_walk: f64,
    phase_walk: f64,
    sideband_phase: f64,
    /// Per channel: (gain·cos ϑc, gain·sin ϑc).
    reach: Vec<(f64, f64)>,
}

/// The environment of one set of housing accelerometers.
#[derive(Debug, Clone)]
pub struct Environment {
    config: EnvironmentConfig,
    paths: Vec<ChannelPath>,
    /// The flow noise's low-pass per channel.
    flow_colour: Vec<Section>,
    /// Flow noise σ per step before its low-pass, m/s².
    flow_sigma: f64,
    /// Bearing noise σ per step at [`BEARING_NOISE_LOAD`], m/s².
    bearing_sigma: f64,
    tones: Vec<ToneState>,
    /// Per harmonic and channel: (cos ϑ, sin ϑ) of the hum's phase.
    hum_phase: Vec<Vec<(f64, f64)>>,
    dt: f64,
    flow_streams: Vec<Xoshiro256PlusPlus>,
    bearing_stream: Xoshiro256PlusPlus,
    tone_stream: Xoshiro256PlusPlus,
    primed: bool,
}

/// The modes of the channel of constants key `key`: the nominal ones
/// scattered by 1 + s·U each.
fn scattered_modes(config: &EnvironmentConfig, key: u64) -> Vec<ModeConfig> {
    let p = &config.path;
    let mut draw = Constants::new(p.seed, key);
    p.modes
        .iter()
        .map(|m| ModeConfig {
            frequency_hz: m.frequency_hz * (1.0 + p.scatter * draw.symmetric()),
            damping_ratio: m.damping_ratio * (1.0 + p.scatter * draw.symmetric()),
            gain: m.gain * (1.0 + p.scatter * draw.symmetric()),
        })
        .collect()
}

/// A channel's key of the seeded constants and its flow-noise stream:
/// its position's (`PositionStreams::environment`, `flow`).
fn keys(c: &ChannelSpec) -> (u64, u64) {
    match (c.position, c.axis) {
        (Some(p), Some(a)) => (p.streams.environment[a.index()], p.streams.flow[a.index()]),
        _ => (
            UNPLACED_BASE + c.noise_stream,
            UNPLACED_BASE + c.noise_stream,
        ),
    }
}

/// A unit phasor at a uniform angle, times `gain`.
fn phasor(gain: f64, draw: &mut Constants) -> (f64, f64) {
    let angle = TAU * draw.uniform();
    (gain * angle.cos(), gain * angle.sin())
}

/// How a channel hears a tone: 0.5 … 1.5 of its amplitude, at a phase of
/// its own.
fn tone_reach(draw: &mut Constants) -> (f64, f64) {
    let gain = 1.0 + 0.5 * draw.symmetric();
    phasor(gain, draw)
}

impl Environment {
    /// From its configuration (checked: [`EnvironmentConfig::check`]) on
    /// `grid`, for the housing accelerometers `channels` (in data order),
    /// noise streams from `seed`.
    pub fn new(
        config: &EnvironmentConfig,
        grid: &SampleGrid,
        seed: u64,
        channels: &[ChannelSpec],
    ) -> Self {
        let fs = grid.step_rate_hz();
        let keys: Vec<(u64, u64)> = channels.iter().map(keys).collect();
        let paths = keys
            .iter()
            .map(|&(key, _)| ChannelPath::new(scattered_modes(config, key), fs))
            .collect();
        let colour = Biquad::bilinear(
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            config.flow_noise.corner_hz,
            fs,
        );
        // Seeded constants of the tones and the hum: the shared key's
        // stream, past the channels' scatter streams, for the shared keys;
        // a channel's own stream past them.
        let mut draw = Constants::new(config.path.seed, SHARED_KEY);
        let shared_tones: Vec<(f64, Vec<(f64, f64)>)> = config
            .tones
            .iter()
            .map(|_| {
                let sideband_phase = TAU * draw.uniform();
                let reach = (0..SHARED_KEYS).map(|_| tone_reach(&mut draw)).collect();
                (sideband_phase, reach)
            })
            .collect();
        let shared_hum: Vec<Vec<(f64, f64)>> = (0..config.hum.harmonics)
            .map(|_| (0..SHARED_KEYS).map(|_| phasor(1.0, &mut draw)).collect())
            .collect();
        let mut own: Vec<Option<Constants>> = keys
            .iter()
            .map(|&(key, _)| {
                (key as usize >= SHARED_KEYS)
                    .then(|| Constants::new(config.path.seed, OWN_PHASE_KEY_BASE + key))
            })
            .collect();
        let mut tones: Vec<ToneState> = shared_tones
            .iter()
            .map(|(sideband_phase, shared)| ToneState {
                amplitude_walk: 0.0,
                phase_walk: 0.0,
                sideband_phase: *sideband_phase,
                reach: keys
                    .iter()
                    .zip(&mut own)
                    .map(|(&(key, _), own)| match own {
                        Some(draw) => tone_reach(draw),
                        None => shared[key as usize],
                    })
                    .collect(),
            })
            .collect();
        let hum_phase = shared_hum
            .iter()
            .map(|shared| {
                keys.iter()
                    .zip(&mut own)
                    .map(|(&(key, _), own)| match own {
                        Some(draw) => phasor(1.0, draw),
                        None => shared[key as usize],
                    })
                    .collect()
            })
            .collect();
        let half_band = (0.5 * fs).sqrt();
        let mut tone_stream = Xoshiro256PlusPlus::stream(seed, TONE_STREAM);
        // Start the modulations in their stationary law.
        for t in &mut tones {
            t.amplitude_walk = tone_stream.standard_normal();
            t.phase_walk = tone_stream.standard_normal();
        }
        Self {
            config: config.clone(),
            paths,
            flow_colour: vec![Section::new(colour); channels.len()],
            flow_sigma: config.flow_noise.density * half_band,
            bearing_sigma: config.bearing_noise_density * half_band,
            tones,
            hum_phase,
            dt: grid.step_rate_hz().recip(),
            flow_streams: keys
                .iter()
                .map(|&(_, flow)| Xoshiro256PlusPlus::stream(seed, flow))
                .collect(),
            bearing_stream: Xoshiro256PlusPlus::stream(seed, BEARING_STREAM),
            tone_stream,
            primed: false,
        }
    }

    /// Channel c's modes, after the scatter.
    pub fn modes(&self, channel: usize) -> &[ModeConfig] {
        self.paths[channel].modes()
    }

    /// The tones at `obs`, per channel, advancing their modulations by a step.
    fn tones(&mut self, obs: &Observation) -> [f64; MAX_CHANNELS] {
        let mut out = [0.0; MAX_CHANNELS];
        for (tone, state) in self.config.tones.iter().zip(&mut self.tones) {
            let rotor = match tone.rotor {
                RotorName::Lp => &obs.drive.lp,
                RotorName::Hp => &obs.drive.hp,
            };
            if tone.jitter > 0.0 {
                // Correlated over a number of turns at the present speed.
                let turn = TAU / rotor.speed.abs().max(1.0);
                let decay = (-self.dt / (tone.correlation_revolutions * turn)).exp();
                let kick = (1.0 - decay * decay).sqrt();
                state.amplitude_walk =
                    decay * state.amplitude_walk + kick * self.tone_stream.standard_normal();
                state.phase_walk =
                    decay * state.phase_walk + kick * self.tone_stream.standard_normal();
            }
            let envelope = tone.amplitude
                * (1.0 + tone.jitter * state.amplitude_walk)
                * (1.0 + tone.sidebands * (rotor.angle + state.sideband_phase).cos());
            let (s, c) = (tone.order * rotor.angle + tone.jitter * state.phase_walk).sin_cos();
            for (o, (gc, gs)) in out.iter_mut().zip(&state.reach) {
                // sin(x + ϑ) = sin x·cos ϑ + cos x·sin ϑ.
                *o += envelope * (s * gc + c * gs);
            }
        }
        out
    }

    /// The hum at time `t`, per channel.
    fn hum(&self, t: f64) -> [f64; MAX_CHANNELS] {
        let mut out = [0.0; MAX_CHANNELS];
        let hum = &self.config.hum;
        for (k, phases) in self.hum_phase.iter().enumerate() {
            let k = (k + 1) as f64;
            let (s, c) = (TAU * k * hum.frequency_hz * t).sin_cos();
            for (o, (pc, ps)) in out.iter_mut().zip(phases) {
                *o += hum.amplitude / k * (s * pc + c * ps);
            }
        }
        out
    }

    /// Turn the accelerometers' physical values at `obs` into what reaches
    /// the housings, the bearing's surfaces at `roughness` relative to new.
    pub fn apply(&mut self, obs: &Observation, roughness: f64, values: &mut [f64]) {
        let n = self.paths.len();
        let values = &mut values[..n];
        let load = obs.forces.bearing.fx.hypot(obs.forces.bearing.fy);
        let bearing_noise = if self.bearing_sigma > 0.0 {
            // Asperity heights ∝ roughness excite the contact linearly.
            self.bearing_sigma * roughness * load / BEARING_NOISE_LOAD
                * self.bearing_stream.standard_normal()
        } else {
            0.0
        };
        let tones = self.tones(obs);
        let hum = self.hum(obs.time);
        let gain = self.config.path.gain;
        if !self.primed {
            for (path, v) in self.paths.iter_mut().zip(values.iter()) {
                path.prime(gain * v);
            }
            self.primed = true;
        }
        for (c, v) in values.iter_mut().enumerate() {
            let flow =
                self.flow_colour[c].run(self.flow_sigma * self.flow_streams[c].standard_normal());
            let u = gain * (*v + bearing_noise) + tones[c] + flow;
            *v = self.paths[c].run(u) + hum[c];
        }
    }

    /// Back to rest (after a simulation reset); noise streams go on.
    pub fn reset(&mut self) {
        for p in &mut self.paths {
            p.reset();
        }
        for f in &mut self.flow_colour {
            f.reset();
        }
        self.primed = false;
    }
}

impl Front for Environment {
    fn apply(&mut self, rig: &rotor_model::Rig, obs: &Observation, values: &mut [f64]) {
        Environment::apply(self, obs, rig.bearing_roughness, values);
    }

    fn reset(&mut self) {
        Environment::reset(self);
    }

    fn clone_box(&self) -> Box<dyn Front> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{FlowNoiseConfig, HumConfig, PathConfig, ToneConfig};
    use rotor_model::drive::{DriveState, Kinematics};
    use rotor_model::rig::{DOF, STATE_LEN};

    const ACCELEROMETERS: usize = 6;

    /// The presets' six housing accelerometers.
    fn housings() -> Vec<ChannelSpec> {
        let three: Vec<_> = ["lp_front", "lp_rear", "hp_front"]
            .iter()
            .map(|n| rotor_model::positions::position(n).unwrap())
            .collect();
        crate::channels::acceleration_channels(&three)
    }

    const DT: f64 = 1.0 / 51_200.0;

    fn quiet() -> EnvironmentConfig {
        EnvironmentConfig {
            path: PathConfig {
                gain: 1.0,
                modes: vec![],
                scatter: 0.0,
                seed: 0,
            },
            tones: vec![],
            hum: HumConfig {
                frequency_hz: 50.0,
                amplitude: 0.0,
                harmonics: 1,
            },
            flow_noise: FlowNoiseConfig {
                density: 0.0,
                corner_hz: 2_000.0,
            },
            bearing_noise_density: 0.0,
        }
    }

    /// Step k at ω1 = 700 rad/s, ω2 = 896 rad/s, a bearing load `load` N.
    fn obs(k: u64, load: f64) -> Observation {
        let t = k as f64 * DT;
        let rotor = |w: f64| Kinematics {
            angle: w * t,
            speed: w,
            accel: 0.0,
        };
        let mut forces = rotor_model::Forces::default();
        forces.bearing.fx = load;
        Observation {
            time: t,
            state: [0.0; STATE_LEN],
            accel: [0.0; DOF],
            forces,
            drive: DriveState {
                lp: rotor(700.0),
                hp: rotor(896.0),
            },
        }
    }

    /// Every channel's output over `n` steps of constant input `input`.
    fn run_all(config: &EnvironmentConfig, input: f64, n: u64, load: f64) -> Vec<[f64; 6]> {
        run_rough(config, input, n, load, 1.0)
    }

    /// [`run_all`] with the bearing's surfaces at `roughness` × new.
    fn run_rough(
        config: &EnvironmentConfig,
        input: f64,
        n: u64,
        load: f64,
        roughness: f64,
    ) -> Vec<[f64; 6]> {
        let grid = SampleGrid::new(DT, 25_600.0).unwrap();
        let mut env = Environment::new(config, &grid, 3, &housings());
        (0..n)
            .map(|k| {
                let mut v = [input; ACCELEROMETERS];
                env.apply(&obs(k, load), roughness, &mut v);
                v
            })
            .collect()
    }

    fn channel(y: &[[f64; 6]], c: usize) -> Vec<f64> {
        y.iter().map(|v| v[c]).collect()
    }

    /// Lock-in amplitude of `y` at `hz`.
    fn lock(y: &[f64], hz: f64) -> f64 {
        let (mut s, mut c) = (0.0, 0.0);
        for (k, v) in y.iter().enumerate() {
            let a = TAU * hz * k as f64 * DT;
            s += v * a.sin();
            c += v * a.cos();
        }
        2.0 * s.hypot(c) / y.len() as f64
    }

    fn rms(y: &[f64]) -> f64 {
        (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt()
    }

    #[test]
    fn the_path_passes_dc_at_its_gain_and_differs_per_channel() {
        // The modes are band-passes: a constant leaves at the gain, from
        // the first step (primed). The scatter moves every mode of every
        // channel within ±scatter of nominal, and no two channels agree.
        let mut c = quiet();
        c.path.gain = 0.25;
        c.path.scatter = 0.2;
        c.path.modes = vec![ModeConfig {
            frequency_hz: 2_500.0,
            damping_ratio: 0.04,
            gain: 3.0,
        }];
        for v in run_all(&c, 2.0, 1000, 0.0) {
            for y in v {
                assert!((y - 0.5).abs() < 1e-9, "{y}");
            }
        }
        let grid = SampleGrid::new(DT, 25_600.0).unwrap();
        let env = Environment::new(&c, &grid, 3, &housings());
        let fs: Vec<f64> = (0..6).map(|ch| env.modes(ch)[0].frequency_hz).collect();
        for (i, f) in fs.iter().enumerate() {
            assert!((f / 2_500.0 - 1.0).abs() <= 0.2, "{f}");
            for g in &fs[..i] {
                assert_ne!(f, g);
            }
        }
    }

    #[test]
    fn a_tone_has_its_order_and_its_shaft_rate_sidebands() {
        // sidebands m: lines at order·fH and (order ± 1)·fH, the side lines
        // m/2 of the centre on every channel (each channel its own gain).
        let mut c = quiet();
        c.tones = vec![ToneConfig {
            rotor: RotorName::Hp,
            order: 37.0,
            amplitude: 0.5,
            sidebands: 0.4,
            jitter: 0.0,
            correlation_revolutions: 3.0,
        }];
        let y = run_all(&c, 0.0, 51_200, 0.0);
        let fh = 896.0 / TAU;
        let mut centres = vec![];
        for ch in 0..6 {
            let y = channel(&y, ch);
            let centre = lock(&y, 37.0 * fh);
            assert!((0.25..=0.75).contains(&centre), "{centre}");
            for side in [36.0, 38.0] {
                let ratio = lock(&y, side * fh) / centre;
                assert!((ratio - 0.2).abs() < 0.005, "{ratio}");
            }
            assert!(lock(&y, 35.0 * fh) < 0.005 * centre);
            centres.push(centre);
        }
        assert!(centres.windows(2).any(|w| (w[0] - w[1]).abs() > 1e-3));
    }

    #[test]
    fn a_jittered_tone_keeps_its_power_and_loses_its_mean_phase() {
        // a, p Ornstein–Uhlenbeck of RMS j: the power stays A²(1 + j²)/2,
        // the synchronous (mean) amplitude falls to A·e^(−j²/2). Over 20 s
        // (740 correlation times of 27 ms) the estimates scatter by about
        // 2j·√(2τ/T) = 0.06 (power) and j·√(2τ/T) = 0.03 (mean).
        let j = 0.6;
        let mut c = quiet();
        let tone = |jitter| ToneConfig {
            rotor: RotorName::Lp,
            order: 29.0,
            amplitude: 1.0,
            sidebands: 0.0,
            jitter,
            correlation_revolutions: 3.0,
        };
        c.tones = vec![tone(0.0)];
        let steady = channel(&run_all(&c, 0.0, 1_024_000, 0.0), 0);
        c.tones = vec![tone(j)];
        let jittered = channel(&run_all(&c, 0.0, 1_024_000, 0.0), 0);
        let f = 29.0 * 700.0 / TAU;
        let mean = lock(&jittered, f) / lock(&steady, f);
        let power = (rms(&jittered) / rms(&steady)).powi(2);
        assert!((mean - (-j * j / 2.0f64).exp()).abs() < 0.1, "mean {mean}");
        assert!((power - (1.0 + j * j)).abs() < 0.18, "power {power}");
    }

    #[test]
    fn hum_has_its_levels_and_a_phase_per_channel() {
        let mut c = quiet();
        c.hum = HumConfig {
            frequency_hz: 50.0,
            amplitude: 0.2,
            harmonics: 3,
        };
        let y = run_all(&c, 0.0, 51_200, 0.0);
        for k in 1..=3 {
            for ch in 0..6 {
                let amplitude = lock(&channel(&y, ch), 50.0 * k as f64);
                assert!(
                    (amplitude - 0.2 / k as f64).abs() < 1e-6,
                    "{k}: {amplitude}"
                );
            }
        }
        // Not the same signal on every channel.
        assert!((0..51_200).any(|k| (y[k][0] - y[k][1]).abs() > 0.01));
    }

    #[test]
    fn flow_and_bearing_noise_have_their_levels() {
        // Flow noise: white of density d (σ² = d²·fs/2 per step) through the
        // bilinear first-order low-pass at fc, whose noise gain is
        // (1/π)∫|H|² dω = c/(1 + c), c = tan(π·fc/fs).
        let mut c = quiet();
        c.flow_noise.density = 1e-2;
        let y = channel(&run_all(&c, 0.0, 400_000, 0.0), 4);
        let fc = 2_000.0;
        let w = (std::f64::consts::PI * fc * DT).tan();
        let expected = 1e-2 * (0.5 / DT * w / (1.0 + w)).sqrt();
        assert!(
            (rms(&y) / expected - 1.0).abs() < 0.02,
            "{} vs {expected}",
            rms(&y)
        );
        // Bearing noise: white, density d at 1 kN, in proportion to load,
        // the same source on every channel (no path: identical).
        let mut c = quiet();
        c.bearing_noise_density = 1e-3;
        assert!(run_all(&c, 0.0, 100, 0.0).iter().all(|v| v[0] == 0.0));
        let y = run_all(&c, 0.0, 200_000, 2_000.0);
        let expected = 2.0 * 1e-3 * (0.5 / DT).sqrt();
        let r = rms(&channel(&y, 0));
        assert!((r / expected - 1.0).abs() < 0.01, "{r} vs {expected}");
        assert!(y.iter().all(|v| v[0] == v[5]));
        // Surfaces 3.5 × as rough as new: 3.5 × the RMS, the same draws
        // (the noise of the same stream, scaled).
        let rough = run_rough(&c, 0.0, 200_000, 2_000.0, 3.5);
        assert!(rough
            .iter()
            .zip(&y)
            .all(|(a, b)| (a[0] - 3.5 * b[0]).abs() <= 1e-12 * a[0].abs().max(1e-9)));
        let r = rms(&channel(&rough, 0));
        assert!((r / (3.5 * expected) - 1.0).abs() < 0.01, "{r}");
    }
}
