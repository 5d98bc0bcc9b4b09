//! Rotor speeds and angles (PHYSICS.md §1): each rotor's angle is the exact
//! integral of its speed, which follows a linear ramp toward a target. A new
//! command starts a new ramp from the current angle and speed, so angles and
//! speeds are continuous across any command and the unbalance forcing sees
//! the true angular acceleration.

use crate::fastmath::sincos::sin_cos_lanes;
use std::sync::atomic::{AtomicU64, Ordering};

/// A number no speed program (nor ramp) had before, for
/// [`Drive::version`]: each one made or changed takes the next.
fn fresh_version() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// One rotor's speed program: a linear ramp from `speed0` at `t0` toward
/// `target` at `rate`, then a hold.
#[derive(Debug, Clone, Copy)]
pub struct SpeedRamp {
    t0: f64,
    angle0: f64,
    speed0: f64,
    target: f64,
    rate: f64,
    /// How long the ramp lasts, s: |target − speed0|/rate (0 for a hold),
    /// taken once, not at every evaluation.
    ramp: f64,
    /// Taken afresh by every ramp made ([`fresh_version`]; a change makes
    /// a new one), so a copy carries its ramp's: equal versions, equal
    /// ramps ([`Drive::version`]).
    version: u64,
}

/// The ramps' values, not their versions.
impl PartialEq for SpeedRamp {
    fn eq(&self, other: &Self) -> bool {
        let key = |r: &Self| (r.t0, r.angle0, r.speed0, r.target, r.rate, r.ramp);
        key(self) == key(other)
    }
}

/// Angle (rad), speed (rad/s) and angular acceleration (rad/s²) at an instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Rotor angle, rad (unwrapped).
    pub angle: f64,
    /// Rotor speed, rad/s.
    pub speed: f64,
    /// Angular acceleration, rad/s².
    pub accel: f64,
}

impl SpeedRamp {
    /// Hold `speed` from time `t0` with angle `angle0`.
    pub fn hold(t0: f64, angle0: f64, speed: f64) -> Self {
        Self::ramp(t0, angle0, speed, speed, 0.0)
    }

    /// A ramp from `speed0` at `t0`, angle `angle0`, toward `target` at
    /// `rate` (none at a rate ≤ 0).
    fn ramp(t0: f64, angle0: f64, speed0: f64, target: f64, rate: f64) -> Self {
        let ramp = if rate > 0.0 {
            (target - speed0).abs() / rate
        } else {
            0.0
        };
        Self {
            t0,
            angle0,
            speed0,
            target,
            rate,
            ramp,
            version: fresh_version(),
        }
    }

    /// Time the ramp needs to reach its target.
    fn ramp_duration(&self) -> f64 {
        self.ramp
    }

    /// Kinematics at time `t` (≥ the ramp's start).
    #[inline(always)]
    pub fn at(&self, t: f64) -> Kinematics {
        let tau = (t - self.t0).max(0.0);
        let ramp = self.ramp_duration();
        let sign = (self.target - self.speed0).signum();
        if tau < ramp {
            let accel = sign * self.rate;
            Kinematics {
                angle: self.angle0 + self.speed0 * tau + 0.5 * accel * tau * tau,
                speed: self.speed0 + accel * tau,
                accel,
            }
        } else {
            let ramp_angle = 0.5 * (self.speed0 + self.target) * ramp;
            Kinematics {
                angle: self.angle0 + ramp_angle + self.target * (tau - ramp),
                speed: self.target,
                accel: 0.0,
            }
        }
    }

    /// From time `t` on, ramp from the present speed toward `target` at `rate`.
    pub fn retarget(&mut self, t: f64, target: f64, rate: f64) {
        let now = self.at(t);
        *self = Self::ramp(t, now.angle, now.speed, target, rate);
    }

    /// From time `t` on, hold `speed` at once (a step in speed, with the
    /// angle continuous): what a sweep's continuation does between points.
    pub fn jump_to(&mut self, t: f64, speed: f64) {
        let now = self.at(t);
        *self = Self::hold(t, now.angle, speed);
    }

    /// The speed this ramp is heading for.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// The hold after the ramp, its constants taken once: valid from
    /// [`Self::holds_from`] on.
    pub(crate) fn hold_after_ramp(&self) -> Hold {
        Hold {
            angle_at_ramp_end: self.angle0 + 0.5 * (self.speed0 + self.target) * self.ramp,
            t0: self.t0,
            ramp: self.ramp,
            speed: self.target,
        }
    }

    /// Whether the speed stays constant (at [`Self::target`]) from time `t`
    /// on: the ramp, if any, is over. Until the next command, the angle then
    /// grows by target·Δt exactly.
    #[inline(always)]
    pub fn holds_from(&self, t: f64) -> bool {
        t - self.t0 >= self.ramp_duration()
    }
}

/// One rotor's kinematics once its ramp is over: the hold branch of
/// [`SpeedRamp::at`] with what does not depend on the time taken once
/// ([`SpeedRamp::hold_after_ramp`]), the same operations on the same numbers, so the
/// same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Hold {
    /// angle0 + the ramp's angle, rad.
    angle_at_ramp_end: f64,
    t0: f64,
    ramp: f64,
    speed: f64,
}

impl Hold {
    /// [`SpeedRamp::at`] at a time `t` from which the ramp holds: there
    /// t − t0 ≥ ramp ≥ 0, so `at`'s clamp of t − t0 at 0 changes nothing.
    #[inline(always)]
    pub(crate) fn at(&self, t: f64) -> Kinematics {
        Kinematics {
            angle: self.angle_at_ramp_end + self.speed * ((t - self.t0) - self.ramp),
            speed: self.speed,
            accel: 0.0,
        }
    }
}

/// Components of a [`SpeedFluctuation`].
const FLUCTUATION_COMPONENTS: usize = 32;

/// The band of a [`SpeedFluctuation`], Hz, and the corner of its spectrum.
const FLUCTUATION_BAND_HZ: (f64, f64) = (0.05, 8.0);
const FLUCTUATION_CORNER_HZ: f64 = 0.5;

/// A random fluctuation of one rotor's speed around its program (the
/// drive's controller, torque ripple, the load's unsteadiness;
/// `drive.speed_fluctuation`, README "Realism levels"): a stationary
/// Gaussian process by the spectral representation (Shinozuka & Deodatis,
/// Appl. Mech. Rev. 44 (1991) 191–204), relative to the programmed speed
/// ω. Its spectrum is first-order, S(f) ∝ 1/(1 + (f/0.5 Hz)²) over
/// 0.05–8 Hz (a correlation time of about 0.3 s): 32 log-spaced sub-bands,
/// each one cosine at a random frequency in it and a random phase, of the
/// sub-band's power. The angle is φ + Σ εk·ω/Ωk·sin(Ωk·t + βk), and the
/// speed and the acceleration are its exact derivatives within a ramp
/// (where ω̈ = 0).
#[derive(Debug, Clone, Copy)]
pub struct SpeedFluctuation {
    /// The relative RMS, seed and stream it was drawn from: they decide
    /// the arrays, so equality compares them.
    origin: (f64, u64, u64),
    amplitude: [f64; FLUCTUATION_COMPONENTS],
    rate: [f64; FLUCTUATION_COMPONENTS],
    phase: [f64; FLUCTUATION_COMPONENTS],
    /// εk/Ωk and εk·Ωk, the angle's and the acceleration's weights (no
    /// division in [`Self::apply`]).
    amplitude_over_rate: [f64; FLUCTUATION_COMPONENTS],
    amplitude_times_rate: [f64; FLUCTUATION_COMPONENTS],
}

impl SpeedFluctuation {
    /// Relative RMS `rms` of the speed, components drawn from stream
    /// `stream` of `seed` (SplitMix64); `None` for `rms` = 0.
    pub fn new(rms: f64, seed: u64, stream: u64) -> Option<Self> {
        (rms > 0.0).then(|| {
            let mut state = seed ^ stream.wrapping_mul(0xa076_1d64_78bd_642f);
            let mut uniform = || {
                state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
                let mut z = state;
                z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
                ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
            };
            let (lo, hi) = (FLUCTUATION_BAND_HZ.0.ln(), FLUCTUATION_BAND_HZ.1.ln());
            let edge = |k: usize| (lo + (hi - lo) * k as f64 / FLUCTUATION_COMPONENTS as f64).exp();
            // The sub-band's share of ∫ S df = f0·atan(f/f0).
            let power = |k: usize| {
                let f0 = FLUCTUATION_CORNER_HZ;
                (edge(k + 1) / f0).atan() - (edge(k) / f0).atan()
            };
            let total: f64 = (0..FLUCTUATION_COMPONENTS).map(power).sum();
            let mut f = Self {
                origin: (rms, seed, stream),
                amplitude: [0.0; FLUCTUATION_COMPONENTS],
                rate: [0.0; FLUCTUATION_COMPONENTS],
                phase: [0.0; FLUCTUATION_COMPONENTS],
                amplitude_over_rate: [0.0; FLUCTUATION_COMPONENTS],
                amplitude_times_rate: [0.0; FLUCTUATION_COMPONENTS],
            };
            for k in 0..FLUCTUATION_COMPONENTS {
                // A cosine of amplitude a has the power a²/2.
                f.amplitude[k] = rms * (2.0 * power(k) / total).sqrt();
                let x = (k as f64 + uniform()) / FLUCTUATION_COMPONENTS as f64;
                f.rate[k] = std::f64::consts::TAU * (lo + x * (hi - lo)).exp();
                f.phase[k] = std::f64::consts::TAU * uniform();
                f.amplitude_over_rate[k] = f.amplitude[k] / f.rate[k];
                f.amplitude_times_rate[k] = f.amplitude[k] * f.rate[k];
            }
            f
        })
    }

    /// The programmed kinematics `k` at `t` with the fluctuation. The 32
    /// components' sines and cosines at once, inline ([`sin_cos_lanes`]:
    /// inside the step loop's AVX2 dispatch, four lanes an instruction; no
    /// libm call), then three sums in four lanes' partial sums (a
    /// reordering of the terms' sum: within a few ulp of the fluctuation).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // parallel arrays, one index
    pub fn apply(&self, t: f64, k: Kinematics) -> Kinematics {
        // A loop, not `array::from_fn` (which is not inlined: baseline code).
        let mut argument = [0.0; FLUCTUATION_COMPONENTS];
        for i in 0..FLUCTUATION_COMPONENTS {
            argument[i] = self.rate[i] * t + self.phase[i];
        }
        let (sin, cos) = sin_cos_lanes(&argument);
        // angle += ω·Σ εk/Ωk·sin, speed += ω̇·Σ εk/Ωk·sin + ω·Σ εk·cos,
        // accel += 2ω̇·Σ εk·cos − ω·Σ εk·Ωk·sin.
        let angle_sum = dot_in_lanes(&self.amplitude_over_rate, &sin);
        let cos_sum = dot_in_lanes(&self.amplitude, &cos);
        let accel_sum = dot_in_lanes(&self.amplitude_times_rate, &sin);
        let (w, alpha) = (k.speed, k.accel);
        Kinematics {
            angle: k.angle + w * angle_sum,
            speed: k.speed + (alpha * angle_sum + w * cos_sum),
            accel: k.accel + (2.0 * alpha * cos_sum - w * accel_sum),
        }
    }
}

/// Σ a·b over the components, in four lanes' partial sums (one vector
/// register each inside the AVX2 dispatch), then the lanes pairwise.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the lane is the index
fn dot_in_lanes(a: &[f64; FLUCTUATION_COMPONENTS], b: &[f64; FLUCTUATION_COMPONENTS]) -> f64 {
    const LANES: usize = 4;
    let mut partial = [0.0; LANES];
    for chunk in 0..FLUCTUATION_COMPONENTS / LANES {
        for lane in 0..LANES {
            let i = chunk * LANES + lane;
            partial[lane] += a[i] * b[i];
        }
    }
    (partial[0] + partial[1]) + (partial[2] + partial[3])
}

impl PartialEq for SpeedFluctuation {
    #[inline(always)]
    fn eq(&self, other: &Self) -> bool {
        self.origin == other.origin
    }
}

/// Both rotors' speed programs. The HP rotor follows the LP one at the speed
/// ratio λ: commands give the LP target, the HP target is λ times it.
#[derive(Debug, Clone, Copy)]
pub struct Drive {
    /// LP rotor.
    pub lp: SpeedRamp,
    /// HP rotor.
    pub hp: SpeedRamp,
    ratio: f64,
    /// Random fluctuations of the LP and HP speeds (none in the presets).
    fluctuation: [Option<SpeedFluctuation>; 2],
    /// Taken afresh whenever `ratio` or `fluctuation` is set ([`Self::version`]).
    version: u64,
}

/// Which speed program a [`Drive`] holds: equal versions, the same program
/// ([`Drive::version`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct DriveVersion([u64; 3]);

/// The programs' values, field by field (not their versions: two equal
/// programs made apart are equal). The step loop compares versions
/// instead (`Drive::version`).
impl PartialEq for Drive {
    fn eq(&self, other: &Self) -> bool {
        let [lp, hp] = &self.fluctuation;
        let [other_lp, other_hp] = &other.fluctuation;
        self.lp == other.lp
            && self.hp == other.hp
            && self.ratio == other.ratio
            && lp == other_lp
            && hp == other_hp
    }
}

/// Both rotors' kinematics at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveState {
    /// LP rotor.
    pub lp: Kinematics,
    /// HP rotor.
    pub hp: Kinematics,
}

impl Drive {
    /// Both rotors holding speed from t = 0, angles zero.
    pub fn constant(lp_speed: f64, ratio: f64) -> Self {
        Self {
            lp: SpeedRamp::hold(0.0, 0.0, lp_speed),
            hp: SpeedRamp::hold(0.0, 0.0, ratio * lp_speed),
            ratio,
            fluctuation: [None; 2],
            version: fresh_version(),
        }
    }

    /// The same program with both speeds fluctuating at relative RMS `rms`,
    /// independently (streams 0 and 1 of `seed`).
    pub fn with_fluctuation(mut self, rms: f64, seed: u64) -> Self {
        self.fluctuation = [0, 1].map(|stream| SpeedFluctuation::new(rms, seed, stream));
        self.version = fresh_version();
        self
    }

    /// Which program this is: the program's own version and its two ramps'.
    /// Every value of a ramp or of the rest of the program takes a version
    /// no other had (a copy keeps it), and nothing outside this module
    /// sets a field, so equal versions mean the same program, whatever was
    /// assigned or copied where (`drive` and `lp`, `hp` are public): three
    /// integers where the comparison of the programs is some forty
    /// instructions, at every step (the stage clock's check).
    #[inline(always)]
    pub(crate) fn version(&self) -> DriveVersion {
        DriveVersion([self.version, self.lp.version, self.hp.version])
    }

    /// Kinematics of both rotors at `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> DriveState {
        let fluctuate = |f: &Option<SpeedFluctuation>, k: Kinematics| match f {
            Some(f) => f.apply(t, k),
            None => k,
        };
        DriveState {
            lp: fluctuate(&self.fluctuation[0], self.lp.at(t)),
            hp: fluctuate(&self.fluctuation[1], self.hp.at(t)),
        }
    }

    /// Whether both rotors hold their speeds from time `t` on (see
    /// [`SpeedRamp::holds_from`]); never with a fluctuation.
    #[inline(always)]
    pub fn holds_from(&self, t: f64) -> bool {
        self.lp.holds_from(t)
            && self.hp.holds_from(t)
            && self.fluctuation.iter().all(Option::is_none)
    }

    /// Both rotors' holds ([`SpeedRamp::hold_after_ramp`]): valid from
    /// [`Self::holds_from`] on.
    pub(crate) fn holds(&self) -> [Hold; 2] {
        [self.lp.hold_after_ramp(), self.hp.hold_after_ramp()]
    }

    /// The speed ratio λ in force.
    pub fn ratio(&self) -> f64 {
        self.ratio
    }

    /// Ramp the LP rotor toward `lp_target` at `lp_rate`, and the HP rotor
    /// toward λ·`lp_target` at λ·`lp_rate` (so the ratio holds throughout
    /// when it does not change). A new ratio applies to the HP target.
    pub fn command(&mut self, t: f64, lp_target: f64, lp_rate: f64, ratio: Option<f64>) {
        if let Some(r) = ratio {
            self.ratio = r;
            self.version = fresh_version();
        }
        let hp_rate = (self.ratio * lp_rate).max(0.0);
        self.lp.retarget(t, lp_target, lp_rate);
        self.hp.retarget(t, self.ratio * lp_target, hp_rate);
    }

    /// Step both speeds at once to `lp_speed` and λ·`lp_speed`, angles
    /// continuous.
    pub fn jump_to(&mut self, t: f64, lp_speed: f64) {
        self.lp.jump_to(t, lp_speed);
        self.hp.jump_to(t, self.ratio * lp_speed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_integrates_exactly() {
        // 100 → 300 rad/s at 50 rad/s²: 4 s of ramp, then hold.
        let mut r = SpeedRamp::hold(0.0, 1.0, 100.0);
        r.retarget(2.0, 300.0, 50.0);
        let k = r.at(2.0 + 3.0);
        assert!((k.speed - 250.0).abs() < 1e-12);
        assert_eq!(k.accel, 50.0);
        // angle: 1 + 100·2 (hold) + 100·3 + ½·50·9
        assert!((k.angle - (1.0 + 200.0 + 300.0 + 225.0)).abs() < 1e-9);
        let k = r.at(2.0 + 6.0);
        assert_eq!(k.speed, 300.0);
        assert_eq!(k.accel, 0.0);
        // 4 s ramp covers (100+300)/2·4 = 800 rad, then 2 s at 300.
        assert!((k.angle - (1.0 + 200.0 + 800.0 + 600.0)).abs() < 1e-9);
    }

    #[test]
    fn holds_once_the_ramp_is_over() {
        let mut d = Drive::constant(500.0, 1.3);
        assert!(d.holds_from(0.0));
        d.command(1.0, 600.0, 100.0, None); // 1 s of ramp for both rotors
        assert!(!d.holds_from(1.5));
        assert!(!d.holds_from(1.999));
        assert!(d.holds_from(2.0 + 1e-9));
        let (a, b) = (d.at(2.5), d.at(3.0));
        assert_eq!(a.lp.accel, 0.0);
        assert!((b.lp.angle - a.lp.angle - 600.0 * 0.5).abs() < 1e-9);
        d.jump_to(4.0, 700.0);
        assert!(d.holds_from(4.0));
    }

    #[test]
    fn a_fluctuation_has_its_rms_and_exact_derivatives() {
        // Relative RMS of the speed over 400 s (20 periods of the slowest
        // component), and speed and acceleration as the angle's derivatives
        // by central differences, on a hold and on a ramp.
        let mut d = Drive::constant(700.0, 1.28).with_fluctuation(0.002, 9);
        assert!(!d.holds_from(0.0));
        let n = 200_000;
        let rms = ((0..n)
            .map(|i| (d.at(i as f64 * 2e-3).lp.speed / 700.0 - 1.0).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        assert!((rms / 0.002 - 1.0).abs() < 0.05, "{rms}");
        d.command(1.0, 900.0, 100.0, None);
        for t in [1.7, 3.5] {
            let h = 1e-4;
            let (a, b, c) = (d.at(t - h), d.at(t), d.at(t + h));
            let speed = (c.lp.angle - a.lp.angle) / (2.0 * h);
            let accel = (c.lp.speed - a.lp.speed) / (2.0 * h);
            assert!(
                (speed - b.lp.speed).abs() < 1e-5 * b.lp.speed,
                "{speed} {}",
                b.lp.speed
            );
            assert!(
                (accel - b.lp.accel).abs() < 1e-3 * b.lp.speed,
                "{accel} {}",
                b.lp.accel
            );
        }
        // Its spectrum: the power below the 0.5 Hz corner over that above
        // is (atan 1 − atan 0.1)/(atan 16 − atan 1) for S ∝ 1/(1 + (f/f0)²)
        // on 0.05–8 Hz (the sub-bands' powers, exactly: 0.5 Hz is an edge
        // of none, so the split is read from the components' rates).
        let f = SpeedFluctuation::new(0.002, 9, 0).unwrap();
        let (mut below, mut above) = (0.0, 0.0);
        for k in 0..FLUCTUATION_COMPONENTS {
            let p = 0.5 * f.amplitude[k].powi(2);
            if f.rate[k] < std::f64::consts::TAU * 0.5 {
                below += p;
            } else {
                above += p;
            }
        }
        let expected = (1.0f64.atan() - 0.1f64.atan()) / (16.0f64.atan() - 1.0f64.atan());
        assert!(
            (below / above / expected - 1.0).abs() < 0.15,
            "{}",
            below / above
        );
        assert!(((below + above).sqrt() / 0.002 - 1.0).abs() < 1e-12);
        // The two rotors fluctuate independently; no fluctuation is none.
        assert_ne!(d.at(2.0).lp.speed / d.at(2.0).hp.speed, 1.0 / 1.28);
        assert!(Drive::constant(700.0, 1.28)
            .with_fluctuation(0.0, 9)
            .holds_from(0.0));
    }

    #[test]
    fn a_version_names_one_program() {
        // A copy keeps its program's version; every change, by a method or
        // by assigning a ramp, gives a new one; an equal program made
        // apart has its own (the clock then resynchronises, needlessly but
        // correctly).
        let d = Drive::constant(500.0, 1.3);
        let copy = d;
        assert_eq!(copy.version(), d.version());
        let twin = Drive::constant(500.0, 1.3);
        assert_eq!(twin, d);
        assert_ne!(twin.version(), d.version());
        let changed = [
            {
                let mut c = d;
                c.command(1.0, 600.0, 100.0, None);
                c
            },
            {
                let mut c = d;
                c.jump_to(1.0, 600.0);
                c
            },
            {
                let mut c = d;
                c.lp = twin.lp;
                c
            },
            {
                let mut c = d;
                c.hp = twin.hp;
                c
            },
            d.with_fluctuation(0.001, 3),
        ];
        for (i, c) in changed.iter().enumerate() {
            assert_ne!(c.version(), d.version(), "change {i}");
        }
    }

    #[test]
    fn commands_keep_angle_and_speed_continuous() {
        let mut d = Drive::constant(500.0, 1.3);
        d.command(0.3, 800.0, 1000.0, None);
        let before = d.at(0.4);
        d.command(0.4, 200.0, 300.0, Some(1.5));
        let after = d.at(0.4);
        assert!((before.lp.angle - after.lp.angle).abs() < 1e-12);
        assert!((before.hp.speed - after.hp.speed).abs() < 1e-12);
        assert_eq!(d.hp.target(), 300.0);
    }
}
