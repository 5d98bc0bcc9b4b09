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
///
/// Settling is adaptive: after `settle`, consecutive windows are measured
/// until their RMS amplitudes agree to `tolerance` (relative), or
/// `max_settle` has passed. The slowest modes of preset `defect` decay with
/// time constants near 0.35 s (ζ ≈ 0.0035 at 130 Hz, `rotor-rig modes
/// --preset defect --bearing static --speed 600`), so a fixed short settle
/// would smear the curve near the resonances, and a fixed long one would
/// waste time away from them, where a small speed step leaves almost no
/// transient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPlan {
    /// First LP speed of the up sweep, rad/s.
    pub from: f64,
    /// Last LP speed of the up sweep, rad/s.
    pub to: f64,
    /// Speed increment, rad/s (> 0).
    pub step: f64,
    /// Least settling time at each speed before measuring, s.
    pub settle: f64,
    /// Measuring window, s.
    pub window: f64,
    /// Two consecutive windows whose RMS amplitudes differ by at most this
    /// fraction end the settling.
    pub tolerance: f64,
    /// Most settling time at each speed, s (the point is then flagged).
    pub max_settle: f64,
}

impl SweepPlan {
    /// Least settling time at each speed, s.
    pub const DEFAULT_SETTLE: f64 = 0.2;
    /// Window, s: ≥ 17 LP turns at 550 rad/s.
    pub const DEFAULT_WINDOW: f64 = 0.2;
    /// Relative agreement of consecutive windows that ends the settling: the
    /// transient left is then about 4 % of the amplitude (a window removes
    /// 45 % of a 0.35 s transient). Tighter, the faulty rig's modulated
    /// response (fault lines beating with 1×) rarely settles at all.
    pub const DEFAULT_TOLERANCE: f64 = 0.02;
    /// Most settling time, s (about 6 time constants of the slowest mode).
    pub const DEFAULT_MAX_SETTLE: f64 = 2.0;

    /// A plan with the default timing.
    pub fn new(from: f64, to: f64, step: f64) -> Self {
        Self {
            from,
            to,
            step,
            settle: Self::DEFAULT_SETTLE,
            window: Self::DEFAULT_WINDOW,
            tolerance: Self::DEFAULT_TOLERANCE,
            max_settle: Self::DEFAULT_MAX_SETTLE,
        }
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
    /// Whether consecutive windows agreed within the tolerance before
    /// `max_settle`.
    pub settled: bool,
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
    let window_time = window_steps as f64 * sim.dt();
    for (i, &w) in speeds.iter().enumerate() {
        sim.drive.jump_to(sim.time(), w);
        // The first point starts from rest: give it longer to settle.
        let settle = if i == 0 {
            4.0 * plan.settle
        } else {
            plan.settle
        };
        sim.advance(settle)?;
        let mut previous: Option<(f64, f64)> = None;
        let mut waited = settle;
        let point = loop {
            let (lp, hp) = measure_window(&mut sim, window_steps, &mut buf)?;
            let agreed = previous.is_some_and(|(plp, php)| {
                (lp - plp).abs() <= plan.tolerance * lp && (hp - php).abs() <= plan.tolerance * hp
            });
            if agreed || waited >= plan.max_settle {
                break SweepPoint {
                    direction,
                    omega1: w,
                    amp_lp: lp,
                    amp_hp: hp,
                    settled: agreed,
                };
            }
            previous = Some((lp, hp));
            waited += window_time;
        };
        on_point(&point);
        points.push(point);
    }
    Ok(points)
}

/// Step through one window, recording both disc centres; their RMS orbit
/// amplitudes (MODEL.md §5).
fn measure_window(
    sim: &mut Simulation,
    steps: usize,
    buf: &mut [Vec<f64>; 4],
) -> Result<(f64, f64), SimError> {
    buf.iter_mut().for_each(Vec::clear);
    for _ in 0..steps {
        sim.step()?;
        let s = sim.state();
        buf[0].push(s[coord::X1]);
        buf[1].push(s[coord::Y1]);
        buf[2].push(s[coord::X2]);
        buf[3].push(s[coord::Y2]);
    }
    Ok((
        orbit_rms(&buf[0], &buf[1]).unwrap_or(f64::NAN),
        orbit_rms(&buf[2], &buf[3]).unwrap_or(f64::NAN),
    ))
}
