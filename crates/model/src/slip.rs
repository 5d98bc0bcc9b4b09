//! Random slip of the bearing's cage (PHYSICS.md §3, "Slip"): the cage's
//! speed over the inner ring is (1 + s·ξ(t)) times that of rolling without
//! slip, ξ an Ornstein–Uhlenbeck process of unit variance and correlation
//! time τ (`bearing.slip`, `bearing.slip_correlation_time`,
//! `bearing.slip_seed`). The cage then lags the no-slip angle by
//! Λ(t) = ∫ s·ξ·(ωc − ω1) dt, a random walk that smears the defect lines,
//! the more the higher the harmonic.
//!
//! Under it lies a mean slip s̄ that falls with the bearing's load F,
//! s̄ = s̄0·F0/(F0 + F) (`bearing.mean_slip`, `bearing.mean_slip_load`): a
//! lightly loaded bearing skids more. The load is the contact force's
//! magnitude, low-passed over τ (the traction follows the load no faster
//! than the slip itself), so θ̇c = ωc + (s·ξ − s̄)·(ωc − ω1).
//!
//! The process is advanced on RK4's stage grid (half steps) by the exact
//! OU recurrence ξ ← a·ξ + √(1 − a²)·N, a = e^(−h/τ), and Λ by the
//! trapezoid; the normal numbers N come from a seeded SplitMix64 stream
//! (polar Box–Muller), so a run is reproducible by seed on any machine.

use crate::config::BearingParams;

/// The cage slip process and the lag it has built up.
#[derive(Debug, Clone, PartialEq)]
pub struct CageSlip {
    /// s, the relative RMS deviation.
    rms: f64,
    /// a = e^(−h/τ) for the half step h.
    decay: f64,
    /// √(1 − a²).
    kick: f64,
    /// SplitMix64 state.
    state: u64,
    /// A second normal number left from the last Box–Muller pair.
    spare: Option<f64>,
    /// ξ now.
    xi: f64,
    /// The cage's lag Λ behind rolling without slip now, rad.
    lag: f64,
    /// s̄0, the mean slip without load.
    unloaded_mean: f64,
    /// F0, the load that halves it, N.
    half_load: f64,
    /// The load low-passed over τ, N.
    load: f64,
    /// The filter's weight per step, 1 − e^(−dt/τ).
    load_weight: f64,
}

impl CageSlip {
    /// The process of bearing `b` on the half-step grid of step `dt`, or
    /// `None` without slip, random or mean (then nothing at all changes in
    /// the model). The load starts at 0 until [`Self::carry`] gives one.
    pub fn new(b: &BearingParams, dt: f64) -> Option<Self> {
        (b.slip > 0.0 || b.mean_slip > 0.0).then(|| {
            let decay = (-0.5 * dt / b.slip_correlation_time).exp();
            let mut slip = Self {
                rms: b.slip,
                decay,
                kick: (1.0 - decay * decay).sqrt(),
                state: b.slip_seed,
                spare: None,
                xi: 0.0,
                lag: 0.0,
                unloaded_mean: b.mean_slip,
                half_load: b.mean_slip_load,
                load: 0.0,
                load_weight: -(-dt / b.slip_correlation_time).exp_m1(),
            };
            // Start in the stationary law, not at ξ = 0.
            slip.xi = slip.normal();
            slip
        })
    }

    /// The lag Λ now, rad.
    pub fn lag(&self) -> f64 {
        self.lag
    }

    /// The slip now: the relative deviation s·ξ − s̄ of the cage's speed
    /// over the inner ring from rolling without slip.
    pub fn slip(&self) -> f64 {
        self.rms * self.xi - self.mean_slip()
    }

    /// The mean slip s̄ = s̄0·F0/(F0 + F) at the low-passed load now: the
    /// fraction by which the lines sit below their kinematic values
    /// ([`crate::frequencies::CharacteristicFrequencies::slipping`]).
    pub fn mean_slip(&self) -> f64 {
        self.unloaded_mean * self.half_load / (self.half_load + self.load)
    }

    /// The bearing carried `load` N over the last step: the low-passed
    /// load moves towards it (or starts there, `first`).
    pub fn carry(&mut self, load: f64, first: bool) {
        if first {
            self.load = load;
        } else {
            self.load += self.load_weight * (load - self.load);
        }
    }

    /// Advance by a half step `h` over which the no-slip rolling speed
    /// ωc − ω1 goes from `rolling_before` to `rolling_after` (rad/s);
    /// returns the new lag. The mean slip holds over the half step.
    pub fn advance(&mut self, h: f64, rolling_before: f64, rolling_after: f64) -> f64 {
        let mean = self.mean_slip();
        let before = (self.rms * self.xi - mean) * rolling_before;
        self.xi = self.decay * self.xi + self.kick * self.normal();
        let after = (self.rms * self.xi - mean) * rolling_after;
        self.lag += 0.5 * h * (before + after);
        self.lag
    }

    /// SplitMix64: the next 64 random bits.
    fn bits(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A standard normal number (polar Box–Muller).
    fn normal(&mut self) -> f64 {
        if let Some(n) = self.spare.take() {
            return n;
        }
        loop {
            let u = 2.0 * ((self.bits() >> 11) as f64 / (1u64 << 53) as f64) - 1.0;
            let v = 2.0 * ((self.bits() >> 11) as f64 / (1u64 << 53) as f64) - 1.0;
            let r2 = u * u + v * v;
            if r2 > 0.0 && r2 < 1.0 {
                let scale = (-2.0 * r2.ln() / r2).sqrt();
                self.spare = Some(v * scale);
                return u * scale;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RigConfig;

    fn process(slip: f64, tau: f64, seed: u64, dt: f64) -> CageSlip {
        let mut b = RigConfig::preset("defect", &[]).unwrap().bearing;
        (b.slip, b.slip_correlation_time, b.slip_seed) = (slip, tau, seed);
        CageSlip::new(&b, dt).unwrap()
    }

    #[test]
    fn no_slip_is_no_process() {
        let b = RigConfig::preset("defect", &[]).unwrap().bearing;
        assert_eq!(b.slip, 0.0);
        assert!(CageSlip::new(&b, 1e-5).is_none());
    }

    #[test]
    fn slip_has_the_rms_and_correlation_time_asked_for() {
        // OU oracle: E[ξ²] = 1, E[ξ(t)ξ(t + T)] = e^(−T/τ).
        let (s, tau, h) = (0.01, 0.02, 1e-3);
        let mut p = process(s, tau, 3, 2.0 * h);
        let n = 2_000_000;
        let lag_steps = 20; // T = 20 ms = τ
        let mut history = vec![0.0; lag_steps];
        let (mut sq, mut cross) = (0.0, 0.0);
        for i in 0..n {
            p.advance(h, 1.0, 1.0);
            let x = p.slip();
            sq += x * x;
            cross += x * history[i % lag_steps];
            history[i % lag_steps] = x;
        }
        let rms = (sq / n as f64).sqrt();
        let corr = cross / sq;
        assert!((rms / s - 1.0).abs() < 0.02, "rms {rms}");
        assert!((corr - (-1.0f64).exp()).abs() < 0.02, "corr {corr}");
    }

    #[test]
    fn the_lag_is_the_integral_of_slip_times_rolling_speed() {
        // Constant rolling speed w: Λ = w·∫ s·ξ dt, trapezoid on the grid.
        let (w, h) = (100.0, 1e-5);
        let mut p = process(0.02, 0.01, 9, 2.0 * h);
        let mut expected = 0.0;
        for _ in 0..10_000 {
            let before = p.slip();
            p.advance(h, w, w);
            expected += 0.5 * h * w * (before + p.slip());
        }
        assert!((p.lag() - expected).abs() < 1e-12, "{} {expected}", p.lag());
        // A seed gives one and the same process.
        let (mut a, mut b) = (process(0.01, 0.02, 4, 1e-5), process(0.01, 0.02, 4, 1e-5));
        for _ in 0..1000 {
            assert_eq!(a.advance(5e-6, 50.0, 50.0), b.advance(5e-6, 50.0, 50.0));
        }
        assert_ne!(process(0.01, 0.02, 5, 1e-5).slip(), a.slip());
    }

    #[test]
    fn mean_slip_falls_with_the_load_and_makes_the_cage_lag_steadily() {
        // s̄ = s̄0·F0/(F0 + F): 3 % unloaded, 1.5 % at F0, 1 % at 2·F0; with
        // no random part the lag is −s̄·w·t exactly (w the rolling speed).
        let mut b = RigConfig::preset("defect", &[]).unwrap().bearing;
        (b.mean_slip, b.mean_slip_load) = (0.03, 400.0);
        let mut p = CageSlip::new(&b, 1e-5).unwrap();
        assert_eq!(p.mean_slip(), 0.03);
        p.carry(400.0, true);
        assert!((p.mean_slip() - 0.015).abs() < 1e-15);
        p.carry(800.0, true);
        assert!((p.mean_slip() - 0.01).abs() < 1e-15);
        assert!((p.slip() + 0.01).abs() < 1e-15, "{}", p.slip());
        let (w, h) = (50.0, 5e-6);
        for _ in 0..20_000 {
            p.advance(h, w, w);
        }
        assert!((p.lag() + 0.01 * w * 0.1).abs() < 1e-12, "{}", p.lag());
        // The load is low-passed over τ: one τ after a step from 800 N to
        // 0 N, 1/e of the step is left.
        let tau = b.slip_correlation_time;
        let steps = (tau / 1e-5).round() as usize;
        for _ in 0..steps {
            p.carry(0.0, false);
        }
        let load = 400.0 * (0.03 / p.mean_slip() - 1.0);
        assert!((load / 800.0 - (-1.0f64).exp()).abs() < 1e-3, "{load}");
    }
}
