//! Amplitude–frequency (run-up / run-down) curves by continuation: each speed
//! starts from the previous speed's final state and rotor angles, so the
//! jump and bistable regions of the nonlinear bearing show between the up
//! and the down sweep.

use crate::analysis::rms::orbit_rms;
use crate::config::RigConfig;
use crate::model::coord;
use crate::sim::{SimError, Simulation};
use serde::Serialize;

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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPlan {
    /// First LP speed of the up sweep, rad/s.
    pub from: f64,
    /// Last LP speed of the up sweep, rad/s.
    pub to: f64,
    /// Speed increment, rad/s (> 0).
    pub step: f64,
    /// Time to settle at each speed before measuring, s.
    pub settle: f64,
    /// Measuring window at each speed, s.
    pub window: f64,
}

impl SweepPlan {
    /// Settling and window defaults: the slowest free decay of preset
    /// `defect` has a time constant near 0.15 s (2m/c), so 0.4 s of settling
    /// after each small speed step leaves under 7 % of the step's transient,
    /// and a 0.2 s window holds ≥ 17 LP turns at 550 rad/s. The sweep tests
    /// (`tests/sweep.rs`) use these defaults.
    pub const DEFAULT_SETTLE: f64 = 0.4;
    /// See [`Self::DEFAULT_SETTLE`].
    pub const DEFAULT_WINDOW: f64 = 0.2;

    /// The speeds of the sweep, in the order they are visited.
    pub fn speeds(&self, direction: Direction) -> Vec<f64> {
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize + 1;
        let mut v: Vec<f64> = (0..n).map(|i| self.from + i as f64 * self.step).collect();
        if direction == Direction::Down {
            v.reverse();
        }
        v
    }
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
}

/// Run one direction. `on_point` is called after each speed (for progress).
pub fn run(
    config: &RigConfig,
    plan: &SweepPlan,
    direction: Direction,
    mut on_point: impl FnMut(&SweepPoint),
) -> Result<Vec<SweepPoint>, SimError> {
    let speeds = plan.speeds(direction);
    let mut sim = Simulation::new(config);
    let window_steps = sim.steps_for(plan.window) as usize;
    let mut buf = [
        Vec::with_capacity(window_steps),
        Vec::with_capacity(window_steps),
        Vec::with_capacity(window_steps),
        Vec::with_capacity(window_steps),
    ];
    let mut points = Vec::with_capacity(speeds.len());
    for (i, &w) in speeds.iter().enumerate() {
        sim.drive.jump_to(sim.time(), w);
        // The first point starts from rest: give it longer to settle.
        let settle = if i == 0 {
            4.0 * plan.settle
        } else {
            plan.settle
        };
        sim.advance(settle)?;
        buf.iter_mut().for_each(Vec::clear);
        for _ in 0..window_steps {
            sim.step()?;
            let s = sim.state();
            buf[0].push(s[coord::X1]);
            buf[1].push(s[coord::Y1]);
            buf[2].push(s[coord::X2]);
            buf[3].push(s[coord::Y2]);
        }
        let point = SweepPoint {
            direction,
            omega1: w,
            amp_lp: orbit_rms(&buf[0], &buf[1]).unwrap_or(f64::NAN),
            amp_hp: orbit_rms(&buf[2], &buf[3]).unwrap_or(f64::NAN),
        };
        on_point(&point);
        points.push(point);
    }
    Ok(points)
}
