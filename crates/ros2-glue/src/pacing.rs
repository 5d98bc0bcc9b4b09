//! Pacing a simulation against the wall clock: the tick timer with honest
//! overrun counting, the measured real-time factor, the two time bases of
//! stamps, and durations that never panic.
//!
//! A simulated node either follows the wall clock (its stamps are the
//! start's wall time plus simulated time) or runs on its own time (stamps
//! are simulated time and it publishes /clock). Which one is chosen once at
//! start, so that stamps never jump when the pace changes live.

use std::time::{Duration, Instant};

use ros2_client::builtin_interfaces::Time;
use tokio::time::{interval, Interval, MissedTickBehavior};

/// A number of seconds that is not a usable [`Duration`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what} = {value} s is not a usable duration: {reason}")]
pub struct DurationError {
    /// The option or parameter it came from.
    pub what: String,
    /// Its value, s.
    pub value: f64,
    /// Why.
    pub reason: String,
}

/// `value` seconds as a duration, or why not (negative, not finite, too
/// large): never a panic, whatever a peer or the command line asked for.
pub fn duration(what: &str, value: f64) -> Result<Duration, DurationError> {
    Duration::try_from_secs_f64(value).map_err(|e| DurationError {
        what: what.to_string(),
        value,
        reason: e.to_string(),
    })
}

/// [`duration`], and not zero (a zero period panics tokio's interval).
pub fn period(what: &str, value: f64) -> Result<Duration, DurationError> {
    let d = duration(what, value)?;
    if d.is_zero() {
        Err(DurationError {
            what: what.to_string(),
            value,
            reason: "must be > 0".into(),
        })
    } else {
        Ok(d)
    }
}

/// How stamps relate to simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeBase {
    /// Wall-clock time of the simulation start plus simulated time.
    Wall {
        /// ns since the Unix epoch at simulated time 0.
        start_ns: i128,
    },
    /// Simulated time since the start; the node publishes /clock.
    Sim,
}

impl TimeBase {
    /// The wall base, starting now.
    pub fn wall_from_now() -> Self {
        TimeBase::Wall {
            start_ns: i128::from(Time::now().to_nanos()),
        }
    }

    /// ns added to simulated time to make a stamp.
    pub fn offset_ns(&self) -> i128 {
        match self {
            TimeBase::Wall { start_ns } => *start_ns,
            TimeBase::Sim => 0,
        }
    }

    /// The stamp of simulated time `sim_ns` (saturating, never wrapping).
    pub fn stamp(&self, sim_ns: u128) -> Time {
        let ns = i128::try_from(sim_ns).unwrap_or(i128::MAX);
        let total = self.offset_ns().saturating_add(ns);
        Time::from_nanos(i64::try_from(total).unwrap_or(i64::MAX))
    }

    /// The stamp of something not tied to a simulated instant
    /// (diagnostics): the wall clock on the wall base, else `sim_ns`.
    pub fn now_stamp(&self, sim_ns: u128) -> Time {
        match self {
            TimeBase::Wall { .. } => Time::now(),
            TimeBase::Sim => self.stamp(sim_ns),
        }
    }

    /// `wall` or `sim`, for diagnostics.
    pub fn name(&self) -> &'static str {
        match self {
            TimeBase::Wall { .. } => "wall",
            TimeBase::Sim => "sim",
        }
    }
}

/// Simulated time per wall time, over a window.
#[derive(Debug, Clone, Copy)]
pub struct RateMeter {
    wall: Instant,
    sim_ns: u128,
}

impl RateMeter {
    /// Start measuring now, at simulated time `sim_ns`.
    pub fn new(sim_ns: u128) -> Self {
        Self {
            wall: Instant::now(),
            sim_ns,
        }
    }

    /// The factor since the last reading; restarts the window.
    pub fn take(&mut self, sim_ns: u128) -> f64 {
        let now = Instant::now();
        let wall = now.duration_since(self.wall).as_secs_f64();
        let sim = sim_ns.saturating_sub(self.sim_ns) as f64 * 1e-9;
        *self = Self { wall: now, sim_ns };
        if wall > 0.0 {
            sim / wall
        } else {
            0.0
        }
    }
}

/// The tick timer. A tick that starts more than one period late counts one
/// overrun (the model is slower than asked); late ticks are caught up in a
/// burst, but after a stall longer than `max_catch_up` the backlog is
/// dropped and each dropped tick counted, so that a stall never turns into
/// a long burst.
#[derive(Debug)]
pub struct Ticker {
    interval: Interval,
    period: Duration,
    max_catch_up: Duration,
}

impl Ticker {
    /// Ticks every `period` (> 0, see [`period`]).
    pub fn new(period: Duration, max_catch_up: Duration) -> Self {
        let mut interval = interval(period);
        interval.set_missed_tick_behavior(MissedTickBehavior::Burst);
        Self {
            interval,
            period,
            max_catch_up,
        }
    }

    /// The period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Wait for the next tick; the overruns it reveals.
    pub async fn tick(&mut self) -> u64 {
        let scheduled = self.interval.tick().await;
        let late = tokio::time::Instant::now().saturating_duration_since(scheduled);
        let mut overruns = u64::from(late > self.period);
        if late > self.max_catch_up {
            overruns += (late.as_secs_f64() / self.period.as_secs_f64()) as u64;
            self.interval.reset();
        }
        overruns
    }

    /// Restart the schedule from now (after running off the timer, so that
    /// the time spent off it is not counted as missed ticks).
    pub fn reset(&mut self) {
        self.interval.reset();
    }

    /// Tick every `period` (> 0) from now on, when it differs: the next
    /// tick is one new period from now, so a change is never counted as an
    /// overrun.
    pub fn set_period(&mut self, period: Duration) {
        if period == self.period {
            return;
        }
        let start = tokio::time::Instant::now() + period;
        self.interval = tokio::time::interval_at(start, period);
        self.interval
            .set_missed_tick_behavior(MissedTickBehavior::Burst);
        self.period = period;
    }
}

/// The wall period of a tick timer at pace `real_time_factor`, such that a
/// tick advances `base` of simulated time whenever the pace allows it:
/// `base` at real time, faster, and running free (0); `base /
/// real_time_factor` when slower than real time (fewer wake-ups for the
/// same simulated work), but never longer than `max` (nor shorter than
/// `base`), so that a slow rig still takes its commands at least every
/// `max` of wall time.
pub fn tick_period_for(base: Duration, real_time_factor: f64, max: Duration) -> Duration {
    if !(real_time_factor > 0.0 && real_time_factor < 1.0) {
        return base;
    }
    let longest = max.max(base);
    Duration::try_from_secs_f64(base.as_secs_f64() / real_time_factor)
        .map_or(longest, |d| d.clamp(base, longest))
}

/// A periodic timer whose period can change live; its first tick is one
/// period after (re)start, not at once.
#[derive(Debug)]
pub struct Periodic {
    interval: Interval,
    period: Duration,
}

impl Periodic {
    /// Every `period` (> 0), missed ticks skipped.
    pub fn new(period: Duration) -> Self {
        let start = tokio::time::Instant::now() + period;
        let mut interval = tokio::time::interval_at(start, period);
        interval.set_missed_tick_behavior(MissedTickBehavior::Skip);
        Self { interval, period }
    }

    /// Wait for the next tick.
    pub async fn tick(&mut self) {
        self.interval.tick().await;
    }

    /// The period.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Change the period (restarting from now) when it differs.
    pub fn set_period(&mut self, period: Duration) {
        if period != self.period {
            *self = Self::new(period);
        }
    }
}

/// At most one event per period (wall time), e.g. /clock when running
/// free, or diagnostics pushed out early.
#[derive(Debug, Clone, Copy)]
pub struct Throttle {
    period: Duration,
    last: Option<Instant>,
}

impl Throttle {
    /// One event per `period`; the first is free.
    pub fn new(period: Duration) -> Self {
        Self { period, last: None }
    }

    /// Whether an event may happen now (without recording it).
    pub fn ready(&self) -> bool {
        self.last.is_none_or(|t| t.elapsed() >= self.period)
    }

    /// Record that the event happened now.
    pub fn mark(&mut self) {
        self.last = Some(Instant::now());
    }

    /// [`Self::ready`], and if so [`Self::mark`].
    pub fn take(&mut self) -> bool {
        let ok = self.ready();
        if ok {
            self.mark();
        }
        ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_from_floats_never_panic() {
        assert_eq!(duration("x", 0.25).unwrap(), Duration::from_millis(250));
        for bad in [-1.0, f64::NAN, f64::INFINITY, 1e300] {
            let e = duration("--duration-s", bad).unwrap_err().to_string();
            assert!(e.starts_with("--duration-s = "), "{e}");
        }
        assert!(period("p", 0.0).unwrap_err().to_string().contains("> 0"));
    }

    #[test]
    fn stamps_saturate_and_bases_differ() {
        let w = TimeBase::Wall { start_ns: 5 };
        assert_eq!(w.stamp(10).to_nanos(), 15);
        assert_eq!(TimeBase::Sim.stamp(10).to_nanos(), 10);
        assert_eq!(TimeBase::Sim.stamp(u128::MAX).to_nanos(), i64::MAX);
        assert_eq!((w.name(), TimeBase::Sim.name()), ("wall", "sim"));
    }

    #[test]
    fn throttle_lets_the_first_through() {
        let mut t = Throttle::new(Duration::from_secs(3600));
        assert!(t.take());
        assert!(!t.take());
    }

    #[test]
    fn slow_paces_tick_less_often_up_to_the_cap() {
        let ms = Duration::from_millis;
        let (base, cap) = (ms(10), ms(100));
        // Real time, faster, free running: the base period.
        for f in [1.0, 2.5, 1000.0, 0.0, -1.0, f64::NAN] {
            assert_eq!(tick_period_for(base, f, cap), base, "{f}");
        }
        // 0.5: 20 ms of wall per 10 ms of simulated time; 0.1: 100 ms.
        assert_eq!(tick_period_for(base, 0.5, cap), ms(20));
        assert_eq!(tick_period_for(base, 0.1, cap), ms(100));
        // Slower still: the cap (each tick then advances 0.01 x 100 ms = 1 ms).
        assert_eq!(tick_period_for(base, 0.01, cap), cap);
        assert_eq!(tick_period_for(base, 1e-300, cap), cap);
        // A base longer than the cap is kept.
        assert_eq!(tick_period_for(ms(500), 0.1, cap), ms(500));
    }

    #[tokio::test(flavor = "current_thread")]
    async fn a_new_period_starts_from_now_without_overruns() {
        let ms = Duration::from_millis;
        let mut t = Ticker::new(ms(10), ms(500));
        assert_eq!(t.tick().await, 0);
        t.set_period(ms(40));
        assert_eq!(t.period(), ms(40));
        let before = std::time::Instant::now();
        assert_eq!(t.tick().await, 0);
        assert!(before.elapsed() >= ms(35), "{:?}", before.elapsed());
    }

    #[tokio::test(flavor = "current_thread")]
    async fn a_stall_counts_its_missed_ticks_and_drops_the_backlog() {
        let period = Duration::from_millis(10);
        let mut t = Ticker::new(period, Duration::from_millis(500));
        assert_eq!(t.tick().await, 0); // the first tick is immediate
                                       // A stall of 0.6 s (the thread blocked, as a slow tick would).
        std::thread::sleep(Duration::from_millis(600));
        let o = t.tick().await;
        assert!(o >= 50, "{o}");
        // The backlog was dropped: the next tick waits for its period.
        let before = std::time::Instant::now();
        t.tick().await;
        assert!(before.elapsed() >= Duration::from_millis(5));
    }
}
