//! Exact sample timestamps: sample k (counted from 0 at the start of the
//! simulation) was taken at exactly k / sample_rate seconds.
//!
//! The rate is held as a fraction num/den of integers, and the time of sample
//! k in nanoseconds is k·10⁹·den/num computed in `u128` and rounded once, so
//! consecutive blocks stay contiguous to the nanosecond for any run length
//! (no floating-point time accumulates anywhere).

/// Nanoseconds per second.
pub const NANOS_PER_SEC: u128 = 1_000_000_000;

/// A sample rate as an exact fraction num/den Hz.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleClock {
    num: u128,
    den: u128,
}

impl SampleClock {
    /// The clock of a rate in Hz. Rates that are whole numbers of Hz (or of
    /// 10⁻ᵈ Hz, d ≤ 6) are represented exactly; any other rate is rounded to
    /// the nearest µHz. Returns `None` for a rate that is not finite and > 0,
    /// or so small or large that it would round to 0 µHz or overflow.
    pub fn new(rate_hz: f64) -> Option<Self> {
        if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz < 1e15) {
            return None;
        }
        let mut den: u128 = 1;
        while den < 1_000_000 {
            let scaled = rate_hz * den as f64;
            if (scaled - scaled.round()).abs() <= 1e-9 * scaled.max(1.0) {
                break;
            }
            den *= 10;
        }
        let num = (rate_hz * den as f64).round();
        if num < 1.0 {
            return None;
        }
        // `num` is a positive whole number below 1e21, exact enough in u128.
        let num = num as u128;
        let g = gcd(num, den);
        Some(Self {
            num: num / g,
            den: den / g,
        })
    }

    /// The clock of `factor` times this rate, exactly (`None` for a
    /// factor of 0 or when the numerator would overflow).
    pub fn times(&self, factor: u64) -> Option<Self> {
        let num = self
            .num
            .checked_mul(u128::from(factor))
            .filter(|n| *n > 0)?;
        let g = gcd(num, self.den);
        Some(Self {
            num: num / g,
            den: self.den / g,
        })
    }

    /// The rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// Time of sample `k` since the start, ns, rounded to the nearest ns
    /// (exact when 10⁹·den/num is a whole number, e.g. 25.6 kHz: 39062.5 ns
    /// per sample rounds half up on odd samples only, never drifts).
    pub fn nanos_of(&self, k: u64) -> u128 {
        let numer = u128::from(k) * NANOS_PER_SEC * self.den;
        (2 * numer + self.num) / (2 * self.num)
    }

    /// Time of sample `k` as (seconds, nanoseconds within the second).
    pub fn sec_nanosec_of(&self, k: u64) -> (u64, u32) {
        split_nanos(self.nanos_of(k))
    }
}

/// Split a nanosecond count into whole seconds and the remaining
/// nanoseconds (< 10⁹), saturating the seconds at `u64::MAX`.
pub fn split_nanos(ns: u128) -> (u64, u32) {
    let sec = u64::try_from(ns / NANOS_PER_SEC).unwrap_or(u64::MAX);
    // The remainder is below 10⁹ and fits a u32.
    let nanosec = (ns % NANOS_PER_SEC) as u32;
    (sec, nanosec)
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_rates_are_exact() {
        let c = SampleClock::new(25_600.0).unwrap();
        assert_eq!(c.nanos_of(0), 0);
        assert_eq!(c.nanos_of(25_600), NANOS_PER_SEC);
        assert_eq!(c.nanos_of(512), 20_000_000);
        assert_eq!(c.sec_nanosec_of(25_600 * 3600 + 1), (3600, 39_063));
    }

    #[test]
    fn decimal_rates_are_exact() {
        let c = SampleClock::new(0.5).unwrap();
        assert_eq!(c.nanos_of(1), 2 * NANOS_PER_SEC);
        let c = SampleClock::new(2560.25).unwrap();
        assert_eq!(c.nanos_of(256_025), 100 * NANOS_PER_SEC);
    }

    #[test]
    fn multiples_are_exact() {
        let c = SampleClock::new(2560.25).unwrap().times(4).unwrap();
        assert_eq!(c, SampleClock::new(10_241.0).unwrap());
        assert_eq!(c.nanos_of(10_241), NANOS_PER_SEC);
        assert!(SampleClock::new(1.0).unwrap().times(0).is_none());
    }

    #[test]
    fn bad_rates_are_refused() {
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-9] {
            assert!(SampleClock::new(r).is_none(), "{r}");
        }
    }
}
