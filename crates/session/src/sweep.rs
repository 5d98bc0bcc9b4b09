//! Amplitude–frequency (run-up / run-down) curves by continuation: each speed
//! starts from the previous speed's final state and rotor angles, so the
//! jump and bistable regions of the nonlinear bearing show between the up
//! and the down sweep.
//!
//! # Settling
//!
//! After each speed step the response is measured in windows of whole
//! *common periods* of the two rotors: with the speed ratio λ = p/q in
//! lowest terms (1.28 = 32/25 for preset `defect`), the LP and HP
//! rotations, and so the unbalance forcing and every tone the nonlinear
//! bearing makes of them (2×, the LP–HP beat at (λ − 1)·fL, …), repeat
//! after q LP turns (25·TL = 32·TH). The RMS over a whole number of common
//! periods does not depend on where the window starts, so two windows
//! differ only by what is left of the transient and by the beats of the
//! roller lines, which no short window removes: the roller pass (Nb·fc)
//! and the defect pass (Nb·(fc − fL)) drift by 6/31 of a roller pitch per
//! common period against the LP–HP pattern for `defect`, a beat of about
//! five common periods (0.9–1.4 s) that moves the RMS of one common period
//! by ~1 % typically and 3–4 % at one speed in ten.
//!
//! Measuring starts right after the speed step ([`SweepPlan::settle`]).
//! Every eighth of a window the two latest back-to-back windows are
//! compared; the point is settled as soon as they agree to the tolerance,
//! and its amplitude is the RMS over both (two common periods). Checking
//! this often catches the moment the beats let the two windows agree
//! instead of waiting for the next fixed window, so few points run to
//! [`SweepPlan::max_settle`], and each speed takes two common periods
//! where the step left no transient.
//!
//! In the multistable regions of a faulty rig (preset `defect` near
//! 809–812 rad/s going up) a state that is unstable but takes ~1 s to
//! leave can be passed over by any finite dwell: which branch the
//! continuation is on there depends on the time spent at each speed.
//!
//! The simulation is stepped in one place, `step_and_sum` (to be routed
//! through [`crate::RigSession`]'s step loop).

use crate::step_loop::{LoopError, StepLoop};
use rotor_analysis::rms::OrbitSums;
use rotor_model::command::{Command, CommandError, Ramp};
use rotor_model::config::RigConfig;
use rotor_model::coord;
use rotor_model::sim::{SimError, Simulation};
use serde::Serialize;
use std::convert::Infallible;
use std::f64::consts::TAU;

/// A sweep that cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A value of the plan breaks a rule.
    #[error("{field} = {value:?}: {rule}")]
    Plan {
        /// The plan's field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: String,
    },
    /// A speed of the sweep is refused by the rig's drive limits.
    #[error("sweep speed: {0}")]
    Speed(#[from] CommandError),
    /// The simulation blew up.
    #[error(transparent)]
    Sim(SimError),
}

/// Which way the speed goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Increasing speed.
    Up,
    /// Decreasing speed.
    Down,
}

impl Direction {
    /// "up" or "down", as in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// Speeds and timing of a sweep.
///
/// Settling is adaptive (module docs): after `settle`, the two latest
/// back-to-back windows are compared every eighth of a window until their
/// RMS amplitudes agree to `tolerance` (relative), or `max_settle` has
/// passed. The slowest modes of preset `defect` decay with time constants
/// near 0.35 s (ζ ≈ 0.0035 at 130 Hz, `rotor-rig modes --preset defect
/// --bearing static --speed 600`), so a fixed short settle would smear the
/// curve near the resonances, and a fixed long one would waste time away
/// from them, where a small speed step leaves almost no transient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPlan {
    /// First LP speed of the up sweep, rad/s.
    pub from: f64,
    /// Last LP speed of the up sweep, rad/s.
    pub to: f64,
    /// Speed increment, rad/s (> 0).
    pub step: f64,
    /// Time at each speed before the first window, s (≥ 0).
    pub settle: f64,
    /// Time at the first speed before its first window, s: that speed
    /// starts from rest.
    pub first_settle: f64,
    /// Least measuring window, s: the window is the shortest whole number of
    /// common periods of the two rotors at least this long
    /// ([`SweepPlan::window_at`]).
    pub window: f64,
    /// Two back-to-back windows whose RMS amplitudes differ by at most this
    /// fraction end the settling.
    pub tolerance: f64,
    /// Most time at each speed, s (the point is then flagged).
    pub max_settle: f64,
}

impl SweepPlan {
    /// Time before the first window at each speed, s. Short: the window
    /// comparison, not this wait, is what rejects the step's transient,
    /// and away from the resonances a step of a few rad/s leaves almost
    /// none.
    pub const DEFAULT_SETTLE: f64 = 0.01;
    /// Time at the first speed before measuring, s (it starts from rest).
    pub const DEFAULT_FIRST_SETTLE: f64 = 0.8;
    /// Least window, s: one common period over 524–1050 rad/s at λ = 1.28
    /// (25 LP turns: 0.29 s at 550 rad/s, 0.17 s at 900 rad/s).
    pub const DEFAULT_WINDOW: f64 = 0.15;
    /// Relative agreement of back-to-back windows that ends the settling.
    /// With windows 0.17–0.29 s long, a window removes 40–55 % of a 0.35 s
    /// transient, so agreement to 2 % leaves about 1.5–3 % of transient.
    pub const DEFAULT_TOLERANCE: f64 = 0.02;
    /// Most time at each speed, s (about 6 time constants of the slowest
    /// mode).
    pub const DEFAULT_MAX_SETTLE: f64 = 2.0;
    /// Back-to-back windows are compared this many times per window length.
    const CHECKS_PER_WINDOW: usize = 8;
    /// Largest denominator of λ taken as a common period, in LP turns.
    const MAX_COMMON_TURNS: u32 = 64;

    /// A plan with the default timing.
    pub fn new(from: f64, to: f64, step: f64) -> Self {
        Self {
            from,
            to,
            step,
            settle: Self::DEFAULT_SETTLE,
            first_settle: Self::DEFAULT_FIRST_SETTLE,
            window: Self::DEFAULT_WINDOW,
            tolerance: Self::DEFAULT_TOLERANCE,
            max_settle: Self::DEFAULT_MAX_SETTLE,
        }
    }

    /// Most speeds in one direction: beyond that a sweep is a typo (a step
    /// of 1e-9 rad/s), not a plan, and its list alone would not fit.
    pub const MAX_POINTS: f64 = 100_000.0;

    /// Check the plan: finite speeds 0 ≤ from < to, a step giving at most
    /// [`Self::MAX_POINTS`] speeds, non-negative timings and a positive
    /// window. The speeds themselves are checked against the rig's drive
    /// limits as they are commanded.
    pub fn check(&self) -> Result<(), SweepError> {
        let bad = |field, value, rule: &str| SweepError::Plan {
            field,
            value,
            rule: rule.to_string(),
        };
        if !(self.from.is_finite() && self.from >= 0.0) {
            return Err(bad("from", self.from, "must be finite and >= 0 rad/s"));
        }
        if !(self.to.is_finite() && self.to > self.from) {
            let rule = format!("must be finite and above from = {:?}", self.from);
            return Err(bad("to", self.to, &rule));
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(bad("step", self.step, "must be finite and > 0 rad/s"));
        }
        let points = (self.to - self.from) / self.step + 1.0;
        if points > Self::MAX_POINTS {
            return Err(bad(
                "step",
                self.step,
                &format!(
                    "gives {points:.3e} speeds, more than the most {}",
                    Self::MAX_POINTS
                ),
            ));
        }
        for (field, v) in [
            ("settle", self.settle),
            ("first_settle", self.first_settle),
            ("tolerance", self.tolerance),
            ("max_settle", self.max_settle),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, v, "must be finite and >= 0"));
            }
        }
        if !(self.window.is_finite() && self.window > 0.0) {
            return Err(bad("window", self.window, "must be finite and > 0 s"));
        }
        Ok(())
    }

    /// The speeds of the sweep, in the order they are visited.
    pub fn speeds(&self, direction: Direction) -> Vec<f64> {
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize + 1;
        let mut v: Vec<f64> = (0..n).map(|i| self.from + i as f64 * self.step).collect();
        if direction == Direction::Down {
            v.reverse();
        }
        v
    }

    /// The measuring window at LP speed `omega1` (rad/s) and speed ratio
    /// `ratio`, s: the shortest whole number of common periods
    /// ([`common_period_turns`]) at least [`SweepPlan::window`] long. Where
    /// one common period is longer than twice that (low speeds) or λ has no
    /// small denominator, the shortest whole number of LP turns instead, and
    /// where a turn is too (near standstill), the window itself.
    pub fn window_at(&self, omega1: f64, ratio: f64) -> f64 {
        let turn = TAU / omega1.abs();
        let common = common_period_turns(ratio).map(|q| f64::from(q) * turn);
        let unit = [common, Some(turn)]
            .into_iter()
            .flatten()
            .find(|&p| p <= 2.0 * self.window)
            .unwrap_or(self.window);
        (self.window / unit).ceil().max(1.0) * unit
    }
}

/// The common period of the LP and HP rotations in LP turns: the least
/// q ≤ 64 with q·λ a whole number (25 for λ = 1.28, 10 for 1.3), or `None`.
pub fn common_period_turns(ratio: f64) -> Option<u32> {
    (1..=SweepPlan::MAX_COMMON_TURNS).find(|&q| {
        let x = f64::from(q) * ratio;
        (x - x.round()).abs() <= 1e-9 * x.abs().max(1.0)
    })
}

/// One point of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Up or down.
    pub direction: Direction,
    /// LP speed ω1, rad/s.
    pub omega1: f64,
    /// RMS orbit amplitude of the LP disc centre, m.
    pub amp_lp: f64,
    /// RMS orbit amplitude of the HP disc centre, m.
    pub amp_hp: f64,
    /// Whether two back-to-back windows agreed within the tolerance before
    /// `max_settle`.
    pub settled: bool,
    /// Integration steps taken at this speed (settling and measuring).
    pub steps: u64,
}

/// The running orbit sums of both discs (LP, HP).
type Sums = [OrbitSums; 2];

/// Step `n` times, adding each step's disc centres to `sums`. The sweep's
/// only stepping, through the session's one step loop (each step's start
/// instant is a sample).
fn step_and_sum(steps: &mut StepLoop, n: usize, sums: &mut Sums) -> Result<(), SweepError> {
    let run = steps.run(n as u64, |_, instant| {
        let s = &instant.state;
        sums[0].add(s[coord::X1], s[coord::Y1]);
        sums[1].add(s[coord::X2], s[coord::Y2]);
        Ok::<(), Infallible>(())
    });
    run.map_err(|e| match e {
        LoopError::Sim(e) => SweepError::Sim(e),
        LoopError::Observer(never) => match never {},
    })
}

/// RMS orbit amplitudes (LP, HP) of the samples between two running sums
/// (PHYSICS.md §5, `rotor_analysis::rms::OrbitSums`).
fn amplitudes(later: &Sums, earlier: &Sums) -> (f64, f64) {
    let amp = |i: usize| later[i].since(&earlier[i]).rms().unwrap_or(f64::NAN);
    (amp(0), amp(1))
}

/// Run one direction. `on_point` is called after each speed (for progress).
pub fn run(
    config: &RigConfig,
    plan: &SweepPlan,
    direction: Direction,
    mut on_point: impl FnMut(&SweepPoint),
) -> Result<Vec<SweepPoint>, SweepError> {
    plan.check()?;
    let speeds = plan.speeds(direction);
    let mut steps = StepLoop::new(Simulation::new(config), None);
    let k = SweepPlan::CHECKS_PER_WINDOW;
    let mut sums: Vec<Sums> = Vec::new();
    let mut points = Vec::with_capacity(speeds.len());
    for (i, &w) in speeds.iter().enumerate() {
        // A step in speed, angles continuous: a command like a peer's, so
        // the drive's limits apply.
        steps.submit(Command::Speed {
            target_lp_speed: w,
            ramp: Ramp::Step,
            speed_ratio: None,
        })?;
        let sim = steps.sim();
        let start = sim.steps();
        let settle = if i == 0 {
            plan.first_settle
        } else {
            plan.settle
        };
        // A window of exactly k checks, each a whole number of steps: off
        // the exact common period by at most k/2 steps (≤ 0.05 % of it).
        let window = plan.window_at(w, sim.drive.ratio());
        let check = ((sim.steps_for(window) as usize + k / 2) / k).max(1);
        let settle_steps = sim.steps_for(settle);
        steps.advance(settle_steps).map_err(SweepError::Sim)?;
        let s = steps.sim().state();
        let mut acc = [
            OrbitSums::about((s[coord::X1], s[coord::Y1])),
            OrbitSums::about((s[coord::X2], s[coord::Y2])),
        ];
        sums.clear();
        sums.push(acc);
        let point = loop {
            step_and_sum(&mut steps, check, &mut acc)?;
            sums.push(acc);
            let j = sums.len() - 1;
            if j < 2 * k {
                continue;
            }
            let (lp0, hp0) = amplitudes(&sums[j - k], &sums[j - 2 * k]);
            let (lp1, hp1) = amplitudes(&sums[j], &sums[j - k]);
            let agreed = (lp1 - lp0).abs() <= plan.tolerance * lp1
                && (hp1 - hp0).abs() <= plan.tolerance * hp1;
            let sim = steps.sim();
            let waited = (sim.steps() - start) as f64 * sim.dt();
            if agreed || waited >= plan.max_settle {
                let (amp_lp, amp_hp) = amplitudes(&sums[j], &sums[j - 2 * k]);
                break SweepPoint {
                    direction,
                    omega1: w,
                    amp_lp,
                    amp_hp,
                    settled: agreed,
                    steps: sim.steps() - start,
                };
            }
        };
        on_point(&point);
        points.push(point);
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn common_period_is_the_denominator_of_the_speed_ratio() {
        assert_eq!(common_period_turns(1.28), Some(25));
        assert_eq!(common_period_turns(1.3), Some(10));
        assert_eq!(common_period_turns(2.0), Some(1));
        assert_eq!(common_period_turns(std::f64::consts::SQRT_2), None);
    }

    #[test]
    fn window_is_whole_common_periods_or_whole_turns() {
        let plan = SweepPlan::new(550.0, 900.0, 1.0);
        let turn = |w: f64| TAU / w;
        // One common period over the defect sweep's range.
        for w in [550.0, 700.0, 900.0] {
            assert!((plan.window_at(w, 1.28) - 25.0 * turn(w)).abs() < 1e-12);
        }
        // Two at high speed, whole turns where a period is too long.
        assert!((plan.window_at(2000.0, 1.28) - 50.0 * turn(2000.0)).abs() < 1e-12);
        let low = plan.window_at(100.0, 1.28);
        assert!((low - 3.0 * turn(100.0)).abs() < 1e-12, "{low}");
        let irrational = plan.window_at(700.0, std::f64::consts::SQRT_2);
        assert!((irrational / turn(700.0) - 17.0).abs() < 1e-9);
        // At standstill, the window as given.
        assert_eq!(plan.window_at(0.0, 1.28), plan.window);
    }

    /// The LP–HP beat of an orbit made of a 1× LP and a 1× HP circle: the
    /// RMS over one common period is the same wherever it starts, over a
    /// fixed 0.2 s it is not.
    #[test]
    fn common_period_window_does_not_see_the_beat_phase() {
        let (w1, ratio, dt) = (600.0, 1.28, 1.0 / 51200.0);
        let orbit = |t: f64| {
            let (a, b) = ((w1 * t).sin_cos(), (ratio * w1 * t).sin_cos());
            (2.0 * a.1 + 1.0 * b.1, 2.0 * a.0 + 1.0 * b.0)
        };
        let spread = |len: f64| {
            let n = (len / dt).round() as usize;
            let rms: Vec<f64> = (0..16)
                .map(|s| {
                    let t0 = s as f64 * 0.013;
                    let mut acc = OrbitSums::default();
                    for i in 0..n {
                        let (x, y) = orbit(t0 + i as f64 * dt);
                        acc.add(x, y);
                    }
                    acc.rms().unwrap_or(f64::NAN)
                })
                .collect();
            let max = rms.iter().cloned().fold(f64::MIN, f64::max);
            let min = rms.iter().cloned().fold(f64::MAX, f64::min);
            (max - min) / max
        };
        let plan = SweepPlan::new(550.0, 900.0, 1.0);
        assert!(spread(plan.window_at(w1, ratio)) < 1e-4);
        assert!(spread(0.2) > 1e-2);
    }
}
