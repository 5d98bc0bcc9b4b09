//! Pacing the replies to parameter sets, within a deadline.
//!
//! Every reply reaches every client of the service (one reply topic), and a
//! client holds only its reply QoS depth (10 by default) of them until it
//! takes them: a burst of judged replies overflows it. Measured with 30
//! rclpy clients × 10 calls at once (tests/ros/test_param_load.py): all
//! replies at once, 14 of 300 answered; paced, 300 of 300; an rclpy node
//! (one call at a time) 78–185.
//!
//! Pacing must not turn into an unbounded wait: replies are sent at least
//! [`BASE_RATE`] per second, and faster than sets have been coming lately
//! ([`KEEP_UP`] × their rate, averaged over [`RATE_TIME_CONSTANT`]), so that
//! a sustained stream is answered as it comes while a one-off burst is
//! spread out; faster still when the backlog would otherwise miss
//! [`REPLY_DEADLINE`], and a reply older than the deadline goes out at
//! once. At most [`MAX_WAITING`] replies wait; the services stop reading
//! sets while that many are in flight.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Replies sent at once after a quiet spell.
const REPLY_BURST: f64 = 8.0;
/// Replies per second when there is no deadline to catch up with.
pub(super) const BASE_RATE: f64 = 66.0;
/// Longest a judged set waits for its reply.
pub(super) const REPLY_DEADLINE: Duration = Duration::from_secs(5);
/// Most replies waiting at a time.
pub(super) const MAX_WAITING: usize = 1024;
/// Time constant of the averaged rate at which sets are judged.
const RATE_TIME_CONSTANT: Duration = Duration::from_secs(8);
/// Replies go out this much faster than sets came lately.
const KEEP_UP: f64 = 2.0;
/// The shortest time left to a deadline that the rate is computed for (a
/// reply at its deadline is sent at once anyway).
const MIN_TIME_LEFT: Duration = Duration::from_millis(50);

/// Replies waiting to be sent, oldest first, with a token bucket.
pub(super) struct Replies<T> {
    waiting: VecDeque<(Instant, T)>,
    tokens: f64,
    last: Instant,
    /// Sets judged per second, averaged, as of `pushed`.
    arrival_rate: f64,
    pushed: Instant,
}

impl<T> Replies<T> {
    /// None waiting, a full burst ready.
    pub(super) fn new(now: Instant) -> Self {
        Self {
            waiting: VecDeque::new(),
            tokens: REPLY_BURST,
            last: now,
            arrival_rate: 0.0,
            pushed: now,
        }
    }

    /// Replies waiting.
    pub(super) fn len(&self) -> usize {
        self.waiting.len()
    }

    /// A reply judged at `now`.
    pub(super) fn push(&mut self, now: Instant, reply: T) {
        self.arrival_rate = self.arrival_rate_at(now) + 1.0 / RATE_TIME_CONSTANT.as_secs_f64();
        self.pushed = now;
        self.waiting.push_back((now, reply));
    }

    /// The averaged rate of judged sets at `now` (an exponential average:
    /// a steady stream of r per second reads r).
    fn arrival_rate_at(&self, now: Instant) -> f64 {
        let dt = now.saturating_duration_since(self.pushed).as_secs_f64();
        self.arrival_rate * (-dt / RATE_TIME_CONSTANT.as_secs_f64()).exp()
    }

    /// The sending rate: [`BASE_RATE`], or [`KEEP_UP`] × the rate sets
    /// came lately, or the rate that sends the backlog before the oldest
    /// reply's deadline, whichever is the highest.
    fn rate(&self, now: Instant) -> f64 {
        let steady = BASE_RATE.max(KEEP_UP * self.arrival_rate_at(now));
        let Some((oldest, _)) = self.waiting.front() else {
            return steady;
        };
        let left = REPLY_DEADLINE
            .saturating_sub(now.saturating_duration_since(*oldest))
            .max(MIN_TIME_LEFT);
        steady.max(self.waiting.len() as f64 / left.as_secs_f64())
    }

    /// The replies to send now, oldest first: those the bucket allows,
    /// every one at its deadline, and any beyond [`MAX_WAITING`].
    pub(super) fn due(&mut self, now: Instant) -> Vec<T> {
        let dt = now.saturating_duration_since(self.last).as_secs_f64();
        self.tokens = (self.tokens + dt * self.rate(now)).min(REPLY_BURST);
        self.last = now;
        let mut out = Vec::new();
        while let Some((judged, _)) = self.waiting.front() {
            let late = now.saturating_duration_since(*judged) >= REPLY_DEADLINE;
            let over = self.waiting.len() > MAX_WAITING;
            if self.tokens >= 1.0 {
                self.tokens -= 1.0;
            } else if !(late || over) {
                break;
            }
            if let Some((_, reply)) = self.waiting.pop_front() {
                out.push(reply);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Send times (s after the start) of `n` replies judged together,
    /// polled every `poll`.
    fn burst(n: usize, poll: Duration) -> Vec<f64> {
        let t0 = Instant::now();
        let mut r = Replies::new(t0);
        for i in 0..n {
            r.push(t0, i);
        }
        let mut sent = Vec::new();
        let mut t = t0;
        while sent.len() < n {
            for _ in r.due(t) {
                sent.push((t - t0).as_secs_f64());
            }
            t += poll;
        }
        sent
    }

    #[test]
    fn a_burst_is_paced_at_the_base_rate_after_its_first_replies() {
        let poll = Duration::from_millis(5);
        let sent = burst(100, poll);
        assert_eq!(sent.iter().filter(|&&t| t == 0.0).count(), 8);
        // 92 more at 66/s: the last one ~1.39 s after the start (one poll
        // of rounding either way).
        let expected = 92.0 / BASE_RATE;
        assert!((sent[99] - expected).abs() <= 0.011, "{}", sent[99]);
    }

    #[test]
    fn no_reply_waits_longer_than_the_deadline() {
        // 1000 judged at once: at 66/s they would take 15 s; the rate rises
        // so that the last leaves by the deadline.
        let sent = burst(1000, Duration::from_millis(5));
        let last = sent[999];
        assert!(last <= REPLY_DEADLINE.as_secs_f64() + 0.005, "{last}");
        // Still spread out, not dumped at the end: half are out by half
        // the deadline (a uniform rate sends 500 at 2.5 s).
        assert!(
            sent[499] <= 0.55 * REPLY_DEADLINE.as_secs_f64(),
            "{}",
            sent[499]
        );
    }

    #[test]
    fn a_sustained_stream_faster_than_the_base_rate_stays_within_the_deadline() {
        // 100 sets a second for 60 s, one poll per 5 ms: every reply within
        // the deadline, and the backlog bounded by the deadline's worth.
        let t0 = Instant::now();
        let mut r = Replies::new(t0);
        let mut judged = VecDeque::new();
        let mut worst = Duration::ZERO;
        let mut late_worst = Duration::ZERO;
        let mut most = 0;
        for k in 0..12_000u32 {
            let now = t0 + Duration::from_millis(5) * k;
            if k % 2 == 0 {
                r.push(now, now);
                judged.push_back(now);
            }
            most = most.max(r.len());
            for at in r.due(now) {
                assert_eq!(judged.pop_front(), Some(at), "in order");
                worst = worst.max(now - at);
                if now - t0 > Duration::from_secs(40) {
                    late_worst = late_worst.max(now - at);
                }
            }
        }
        assert!(worst <= REPLY_DEADLINE, "{worst:?}");
        assert!(most <= 100 * REPLY_DEADLINE.as_secs() as usize, "{most}");
        // Once the averaged rate has caught up with the stream, replies go
        // as the sets come: the last ones wait at most a poll or two.
        assert!(late_worst <= Duration::from_millis(20), "{late_worst:?}");
    }

    #[test]
    fn beyond_the_bound_replies_go_at_once() {
        let t0 = Instant::now();
        let mut r = Replies::new(t0);
        for i in 0..MAX_WAITING + 50 {
            r.push(t0, i);
        }
        let first = r.due(t0);
        assert!(first.len() >= 50, "{}", first.len());
        assert!(r.len() <= MAX_WAITING);
    }
}
