//! The sample grid: the integration step rate, the decimation factor D and
//! the output sample rate, checked once. Everything that needs one of them
//! (the filters' design rates, the noise level, the sampling instants, the
//! timestamps) asks a [`SampleGrid`].
//!
//! Sample k is taken at global step k·D, i.e. at exactly k / sample_rate
//! seconds; both clocks are exact fractions ([`SampleClock`]), so no time
//! is ever accumulated in floating point.

use crate::clock::SampleClock;

/// Relative tolerance on "the step rate is a whole multiple of the sample
/// rate" (1/time_step is rarely an exact binary number).
pub const RATIO_TOLERANCE: f64 = 1e-6;

/// Why there is no sample grid for a time step and a sample rate.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The integration step is not a finite positive number of seconds.
    #[error("time step {time_step} s must be finite and > 0")]
    TimeStep {
        /// The time step given, s.
        time_step: f64,
    },
    /// The sample rate cannot be held as an exact clock (not finite and
    /// positive, or rounding to 0 µHz, or 10¹⁵ Hz or more).
    #[error("sample rate {sample_rate_hz} Hz must be finite, > 0 and below 1e15 Hz")]
    SampleRate {
        /// The sample rate given, Hz.
        sample_rate_hz: f64,
    },
    /// The step rate is not a whole multiple of the sample rate.
    #[error(
        "the step rate 1/time_step = {step_rate_hz} Hz is not a whole multiple of the sample rate {sample_rate_hz} Hz (ratio {ratio})"
    )]
    NotWholeMultiple {
        /// 1 / time step, Hz.
        step_rate_hz: f64,
        /// The sample rate given, Hz.
        sample_rate_hz: f64,
        /// Their ratio.
        ratio: f64,
    },
}

/// Step rate, decimation and sample rate of a run, consistent by
/// construction: step rate = D × sample rate exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleGrid {
    time_step: f64,
    decimation: u64,
    sample_clock: SampleClock,
    step_clock: SampleClock,
}

impl SampleGrid {
    /// The grid of integration step `time_step` (s) and output rate
    /// `sample_rate_hz`: 1/time_step must be a whole multiple D ≥ 1 of the
    /// sample rate (within [`RATIO_TOLERANCE`]).
    pub fn new(time_step: f64, sample_rate_hz: f64) -> Result<Self, GridError> {
        if !(time_step.is_finite() && time_step > 0.0) {
            return Err(GridError::TimeStep { time_step });
        }
        let sample_clock =
            SampleClock::new(sample_rate_hz).ok_or(GridError::SampleRate { sample_rate_hz })?;
        let step_rate_hz = 1.0 / time_step;
        let ratio = step_rate_hz / sample_rate_hz;
        let whole = ratio.round();
        let not_whole = GridError::NotWholeMultiple {
            step_rate_hz,
            sample_rate_hz,
            ratio,
        };
        // `whole` < 2^64 is checked before the conversion.
        if !((1.0..1.8e19).contains(&whole) && (ratio - whole).abs() <= RATIO_TOLERANCE * ratio) {
            return Err(not_whole);
        }
        let decimation = whole as u64;
        let step_clock = sample_clock.times(decimation).ok_or(not_whole)?;
        Ok(Self {
            time_step,
            decimation,
            sample_clock,
            step_clock,
        })
    }

    /// The integration step it was built from, s.
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// Integration steps per sample, D ≥ 1.
    pub fn decimation(&self) -> u64 {
        self.decimation
    }

    /// The step rate D × sample rate, Hz (1/time_step within
    /// [`RATIO_TOLERANCE`]); the rate the step-rate filters are designed at.
    pub fn step_rate_hz(&self) -> f64 {
        self.step_clock.rate_hz()
    }

    /// The output sample rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_clock.rate_hz()
    }

    /// The exact clock of the samples.
    pub fn sample_clock(&self) -> SampleClock {
        self.sample_clock
    }

    /// The exact clock of the integration steps.
    pub fn step_clock(&self) -> SampleClock {
        self.step_clock
    }

    /// Whether global step `step` is a sampling instant (a multiple of D).
    pub fn is_sampling_step(&self, step: u64) -> bool {
        step.is_multiple_of(self.decimation)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_grid() {
        let g = SampleGrid::new(1.0 / 51_200.0, 25_600.0).unwrap();
        assert_eq!(g.decimation(), 2);
        assert_eq!(g.step_rate_hz(), 51_200.0);
        assert_eq!(g.sample_rate_hz(), 25_600.0);
        assert_eq!(g.step_clock(), SampleClock::new(51_200.0).unwrap());
        assert!(g.is_sampling_step(0) && !g.is_sampling_step(1) && g.is_sampling_step(2));
    }

    #[test]
    fn a_rate_that_does_not_divide_the_step_rate_is_refused_with_its_values() {
        let e = SampleGrid::new(1.0 / 51_200.0, 30_000.0).unwrap_err();
        let GridError::NotWholeMultiple {
            step_rate_hz,
            sample_rate_hz,
            ratio,
        } = e
        else {
            panic!("{e:?}")
        };
        assert_eq!((step_rate_hz, sample_rate_hz), (51_200.0, 30_000.0));
        assert!((ratio - 51_200.0 / 30_000.0).abs() < 1e-12);
        assert!(e.to_string().contains("30000 Hz"), "{e}");
        // A sample rate above the step rate: D would be 0.
        assert!(matches!(
            SampleGrid::new(1e-3, 3000.0),
            Err(GridError::NotWholeMultiple { .. })
        ));
        assert!(matches!(
            SampleGrid::new(0.0, 1.0),
            Err(GridError::TimeStep { .. })
        ));
        assert!(matches!(
            SampleGrid::new(1e-3, f64::NAN),
            Err(GridError::SampleRate { .. })
        ));
    }

    #[test]
    fn a_step_rate_within_the_tolerance_gives_the_exact_grid() {
        let g = SampleGrid::new(1.0 / (3.0 * 25_600.0), 25_600.0).unwrap();
        assert_eq!(g.decimation(), 3);
        assert_eq!(g.step_clock().nanos_of(76_800), 1_000_000_000);
    }
}
