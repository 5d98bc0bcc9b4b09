//! The one interface of the sensor chain's stages.
//!
//! As in gz-sensors' `Noise` (one interface, a factory per kind), every
//! stage — filter, noise, offset, converter, range clip — is a [`Stage`],
//! made by its kind's factory from its configuration section:
//!
//! | kind | factory | rate |
//! |------|---------|------|
//! | housing resonance | [`crate::sensors::filter::housing_resonance`] | step |
//! | anti-alias low-pass | [`crate::sensors::filter::anti_alias`] | step |
//! | IEPE high-pass | [`crate::sensors::filter::iepe_high_pass`] | sample |
//! | white noise | [`crate::sensors::noise::white_noise`] | sample |
//! | probe gap | [`crate::sensors::adc::offset`] | sample |
//! | ADC | [`crate::sensors::adc::converter`] | sample |
//! | probe range | [`crate::sensors::adc::range_clip`] | sample |
//!
//! A stage works on all the channels of a set at once: it is handed one
//! value per channel (`values[c]` for the set's channel c) and transforms
//! them in place, keeping its state per channel in structure-of-arrays
//! form, so that one loop over the channels updates them all (the compiler
//! vectorises it; the channels share the stage's coefficients).

use std::fmt::Debug;

use crate::channels::MAX_CHANNELS;

/// The values of one step (or sample) of a set, in a run of them
/// ([`Stage::process_rows`]): the set's channels first, in data order;
/// the values above its channel count are unused and stay 0.
pub type Row = [f64; MAX_CHANNELS];

/// The rate a stage runs at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rate {
    /// Every integration step (filters whose input is not yet band
    /// limited: the anti-alias filter and what precedes it).
    Step,
    /// Every D-th step, on the values kept (after the decimation).
    Sample,
}

/// One stage of a sensor chain, for all the channels of a set.
pub trait Stage: Debug + Send + Sync {
    /// The kind, for messages and diagnostics (e.g. `"anti_alias"`).
    fn kind(&self) -> &'static str;

    /// The rate it runs at.
    fn rate(&self) -> Rate;

    /// Process one value per channel, in place.
    fn process(&mut self, values: &mut [f64]);

    /// [`Self::process`] on the first `channels` values of each of `rows`,
    /// in order: consecutive steps (or samples) at once, with the same
    /// result, bit for bit, as row by row. A stage whose per-call cost
    /// matters overrides it (the filter banks keep their state in
    /// registers through the run).
    fn process_rows(&mut self, rows: &mut [Row], channels: usize) {
        for row in rows {
            self.process(&mut row[..channels]);
        }
    }

    /// Take the steady state of the constant inputs `values` (as if each
    /// had been fed forever), and replace them by the stage's steady
    /// outputs, so that a chain starts without a transient. Stages without
    /// memory leave the values as they are and draw nothing.
    fn prime(&mut self, _values: &mut [f64]) {}

    /// Back to rest (after a simulation reset). Noise streams go on where
    /// they were.
    fn reset(&mut self) {}

    /// Per channel, the outputs that hit an end of the stage's range so
    /// far (`None` for a stage without a range).
    fn clipped(&self) -> Option<&[u64]> {
        None
    }

    /// A boxed copy (for `Clone` of the chains).
    fn clone_box(&self) -> Box<dyn Stage>;
}

impl Clone for Box<dyn Stage> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// Run `$body` with the const `$l` the lanes of `$channels` rounded up to a
/// multiple of four (at most [`MAX_CHANNELS`]; more run as that many), so
/// that its loops have a length known to the compiler.
macro_rules! in_lanes {
    ($channels:expr, |$l:ident| $body:expr) => {{
        const _: () = assert!(
            $crate::channels::MAX_CHANNELS == 16,
            "list every lane count"
        );
        match $channels.div_ceil(4) {
            0 => {}
            1 => {
                const $l: usize = 4;
                $body
            }
            2 => {
                const $l: usize = 8;
                $body
            }
            3 => {
                const $l: usize = 12;
                $body
            }
            _ => {
                const $l: usize = 16;
                $body
            }
        }
    }};
}
pub(crate) use in_lanes;
