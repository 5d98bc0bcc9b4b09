//! One housing accelerometer's transfer path of the signal environment
//! ([`crate::config::PathConfig`]): y = u + Σ Hm(u), the casing's modes in
//! parallel (modal superposition), each a resonant band-pass
//! Hm(s') = gm·2ζm·s'/(1 + 2ζm·s' + s'²), s' = s/(2π·fm), by the
//! prewarped bilinear transform (exact gain gm at fm).

use super::filter::Biquad;
use crate::config::ModeConfig;

/// One second-order section with its state (transposed direct form II).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Section {
    b: [f64; 3],
    a: [f64; 2],
    s: [f64; 2],
}

impl Section {
    pub(crate) fn new(q: Biquad) -> Self {
        let [a1, a2] = q.denominator();
        Self {
            b: q.numerator(),
            a: [a1, a2],
            s: [0.0; 2],
        }
    }

    #[inline]
    pub(crate) fn run(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.s[0];
        self.s[0] = self.b[1] * x - self.a[0] * y + self.s[1];
        self.s[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// The state of a constant input `x` held forever.
    pub(crate) fn prime(&mut self, x: f64) {
        let y = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]) * x;
        self.s[1] = self.b[2] * x - self.a[1] * y;
        self.s[0] = self.b[1] * x - self.a[0] * y + self.s[1];
    }

    pub(crate) fn reset(&mut self) {
        self.s = [0.0; 2];
    }
}

/// The resonant band-pass of `mode` at step rate `fs_hz`.
pub fn mode_section(mode: &ModeConfig, fs_hz: f64) -> Biquad {
    let z2 = 2.0 * mode.damping_ratio;
    Biquad::bilinear(
        [0.0, mode.gain * z2, 0.0],
        [1.0, z2, 1.0],
        mode.frequency_hz,
        fs_hz,
    )
}

/// One channel's modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelPath {
    modes: Vec<ModeConfig>,
    sections: Vec<Section>,
}

impl ChannelPath {
    /// The path through `modes` (already scattered for this channel) at
    /// step rate `fs_hz`.
    pub fn new(modes: Vec<ModeConfig>, fs_hz: f64) -> Self {
        let sections = modes
            .iter()
            .map(|m| Section::new(mode_section(m, fs_hz)))
            .collect();
        Self { modes, sections }
    }

    /// This channel's modes.
    pub fn modes(&self) -> &[ModeConfig] {
        &self.modes
    }

    /// u through the path.
    #[inline]
    pub fn run(&mut self, u: f64) -> f64 {
        let mut y = u;
        for s in &mut self.sections {
            y += s.run(u);
        }
        y
    }

    /// At rest under a constant input `u` (no start-up transient).
    pub fn prime(&mut self, u: f64) {
        for s in &mut self.sections {
            s.prime(u);
        }
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        for s in &mut self.sections {
            s.reset();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_sine_at_a_mode_passes_at_one_plus_its_gain_and_dc_at_one() {
        // H(fm) = 1 + gm (the band-pass is real and gm at its centre,
        // exactly by the prewarping), H(0) = 1.
        let fs = 51_200.0;
        let mode = ModeConfig {
            frequency_hz: 3_200.0,
            damping_ratio: 0.03,
            gain: 4.0,
        };
        let section = mode_section(&mode, fs);
        let h = section.response(3_200.0, fs);
        assert!((h.re - 4.0).abs() < 1e-9 && h.im.abs() < 1e-9, "{h}");
        assert!(section.dc_gain().abs() < 1e-12);
        let mut path = ChannelPath::new(vec![mode], fs);
        path.prime(2.0);
        assert!((path.run(2.0) - 2.0).abs() < 1e-12);
        // Steady state of a sine at fm after 2 s (τ = 1/(ζ·ωm) = 1.7 ms).
        path.reset();
        let n = 2 * 51_200;
        let (mut s, mut c) = (0.0, 0.0);
        for k in 0..n {
            let a = TAU * 3_200.0 * k as f64 / fs;
            let y = path.run(a.sin());
            if k >= n / 2 {
                s += y * a.sin();
                c += y * a.cos();
            }
        }
        let amplitude = 2.0 * s.hypot(c) / (n / 2) as f64;
        assert!((amplitude - 5.0).abs() < 1e-3, "{amplitude}");
    }
}
