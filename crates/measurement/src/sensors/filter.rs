//! Digital filters of the sensor chains, run at the integration step rate.
//!
//! Every filter is a cascade of second-order sections designed from an analog
//! prototype by the bilinear transform, prewarped so that one chosen
//! frequency comes out exact: the corner of a low- or high-pass, the natural
//! frequency of a resonance. With s' = s/ω0 the prototype's normalised
//! Laplace variable, the transform is
//!
//! ```text
//! s' = cot(π·f0/fs) · (1 − z⁻¹)/(1 + z⁻¹)
//! ```
//!
//! so the digital response at frequency f equals the analog one at
//! s' = j·tan(π·f/fs)/tan(π·f0/fs). That gives closed forms the tests check
//! against: a Butterworth low-pass of order N has exactly
//! |H(f)| = 1/√(1 + r^(2N)) with r = tan(π·f/fs)/tan(π·fc/fs) (unity at DC,
//! 1/√2 at the corner, zero at fs/2).
//!
//! Sections run in transposed direct form II, the form with the best
//! round-off behaviour in floating point. A [`FilterBank`] runs one cascade
//! on every channel of a set: the channels share the coefficients and keep
//! their state in structure-of-arrays form, so each section is one loop
//! over the channels that the compiler vectorises, and the channels'
//! independent recursions overlap instead of waiting on each other.

use super::stage::{Rate, Row, Stage};
use crate::channels::MAX_CHANNELS;
use crate::config::{AntiAliasConfig, HighPassConfig, ResonanceConfig};
use crate::grid::SampleGrid;
use num_complex::Complex;
use rotor_model::wide::Wide;
use std::f64::consts::PI;

/// The coefficients of one second-order section
/// y/x = (b0 + b1·z⁻¹ + b2·z⁻²)/(1 + a1·z⁻¹ + a2·z⁻²). A first-order section
/// has b2 = a2 = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// From its coefficients (a0 already normalised to 1).
    pub fn new(b: [f64; 3], a: [f64; 2]) -> Self {
        Self { b, a }
    }

    /// The bilinear transform of the analog prototype N(s')/D(s'), whose
    /// polynomials are given in ascending powers of s' = s/(2π·f0):
    /// `num = [n0, n1, n2]` is n0 + n1·s' + n2·s'². `f0_hz` (below fs/2) is
    /// the frequency that maps exactly. A prototype of first order (n2 and
    /// d2 zero) gives a first-order section, not a second-order one with a
    /// cancelling pole and zero at z = −1.
    pub fn bilinear(num: [f64; 3], den: [f64; 3], f0_hz: f64, fs_hz: f64) -> Self {
        let c = 1.0 / (PI * f0_hz / fs_hz).tan();
        if num[2] == 0.0 && den[2] == 0.0 {
            // Multiply through by (1 + z⁻¹).
            let (b0, b1) = (num[0] + num[1] * c, num[0] - num[1] * c);
            let (a0, a1) = (den[0] + den[1] * c, den[0] - den[1] * c);
            Self::new([b0 / a0, b1 / a0, 0.0], [a1 / a0, 0.0])
        } else {
            // Multiply through by (1 + z⁻¹)².
            let expand = |p: [f64; 3]| {
                let c2 = c * c;
                [
                    p[0] + p[1] * c + p[2] * c2,
                    2.0 * p[0] - 2.0 * p[2] * c2,
                    p[0] - p[1] * c + p[2] * c2,
                ]
            };
            let (b, a) = (expand(num), expand(den));
            Self::new(
                [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
                [a[1] / a[0], a[2] / a[0]],
            )
        }
    }

    /// The numerator coefficients b0, b1, b2.
    pub fn numerator(&self) -> [f64; 3] {
        self.b
    }

    /// The denominator coefficients a1, a2 (a0 = 1).
    pub fn denominator(&self) -> [f64; 2] {
        self.a
    }

    /// Gain at DC, H(z = 1).
    pub fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    /// Complex frequency response H(e^{j2πf/fs}).
    pub fn response(&self, f_hz: f64, fs_hz: f64) -> Complex<f64> {
        let z1 = Complex::from_polar(1.0, -2.0 * PI * f_hz / fs_hz);
        let z2 = z1 * z1;
        (self.b[0] + z1 * self.b[1] + z2 * self.b[2]) / (1.0 + z1 * self.a[0] + z2 * self.a[1])
    }
}

/// Sections in series (coefficients only).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cascade {
    sections: Vec<Biquad>,
}

impl Cascade {
    /// From its sections, first applied first.
    pub fn new(sections: Vec<Biquad>) -> Self {
        Self { sections }
    }

    /// The sections.
    pub fn sections(&self) -> &[Biquad] {
        &self.sections
    }

    /// Complex frequency response at `f_hz`.
    pub fn response(&self, f_hz: f64, fs_hz: f64) -> Complex<f64> {
        self.sections
            .iter()
            .fold(Complex::new(1.0, 0.0), |h, s| h * s.response(f_hz, fs_hz))
    }

    /// |H| at `f_hz`.
    pub fn gain(&self, f_hz: f64, fs_hz: f64) -> f64 {
        self.response(f_hz, fs_hz).norm()
    }
}

/// One value per channel, aligned to the width of an SSE2 register (two
/// f64 lanes).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(16))]
struct PerChannel<const N: usize>([f64; N]);

/// One section's state, for every channel.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SectionState<const N: usize> {
    s0: PerChannel<N>,
    s1: PerChannel<N>,
}

impl<const N: usize> SectionState<N> {
    const REST: Self = Self {
        s0: PerChannel([0.0; N]),
        s1: PerChannel([0.0; N]),
    };
}

/// One cascade run on the `N` channels of a set ([`Stage`]), with the
/// channels' state in structure-of-arrays form: each section, its
/// coefficients held in registers, updates all `N` channels in one loop
/// of a length known to the compiler, which vectorises it with no
/// remainder or aliasing checks (two channels per SSE2 instruction, four
/// per AVX instruction on a processor that has AVX2, see `Wide`); the
/// channels' recursions are independent, so they overlap in the pipeline.
/// The state has `L` ≥ `N` lanes: the lanes above `N` are fed zeros and
/// stay at rest, so that [`filter_bank`] can round a set's channels up to
/// whole AVX registers (four lanes) instead of leaving a remainder the
/// compiler shuffles.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterBank<const N: usize, const L: usize = N> {
    kind: &'static str,
    rate: Rate,
    cascade: Cascade,
    /// Section k's state at `state[k]`.
    state: Vec<SectionState<L>>,
    wide: Wide,
}

/// One section (`section`, state `state`) on the `L` lanes of every row of
/// `rows`, row after row, its state in registers through the run: per
/// lane the arithmetic of [`run_sections`], in its order. The run is short
/// enough to stay in the L1 cache between the sections.
#[inline(always)]
fn run_section_on_rows<const L: usize>(
    section: &Biquad,
    state: &mut SectionState<L>,
    rows: &mut [Row],
) {
    let ([b0, b1, b2], [a1, a2]) = (section.b, section.a);
    let (mut s0, mut s1) = (state.s0.0, state.s1.0);
    for row in rows.iter_mut() {
        let Some(x) = row.first_chunk_mut::<L>() else {
            unreachable!("a bank's lanes fit a row (checked by the caller)")
        };
        for ((v, s0), s1) in x.iter_mut().zip(&mut s0).zip(&mut s1) {
            // Transposed direct form II, as run_sections.
            let input = *v;
            let y = b0 * input + *s0;
            *s0 = b1 * input - a1 * y + *s1;
            *s1 = b2 * input - a2 * y;
            *v = y;
        }
    }
    (state.s0.0, state.s1.0) = (s0, s1);
}

/// Every section of `sections` (state `state`) on the `N` values `x`, in
/// place: the body of [`FilterBank::process`].
#[inline(always)]
fn run_sections<const N: usize>(
    sections: &[Biquad],
    state: &mut [SectionState<N>],
    x: &mut [f64; N],
) {
    for (section, st) in sections.iter().zip(state) {
        let ([b0, b1, b2], [a1, a2]) = (section.b, section.a);
        let channels = x.iter_mut().zip(&mut st.s0.0).zip(&mut st.s1.0);
        for ((v, s0), s1) in channels {
            // Transposed direct form II.
            let input = *v;
            let y = b0 * input + *s0;
            *s0 = b1 * input - a1 * y + *s1;
            *s1 = b2 * input - a2 * y;
            *v = y;
        }
    }
}

impl<const N: usize, const L: usize> FilterBank<N, L> {
    /// `cascade` at rest on `N` channels (in `L` lanes), run at `rate`;
    /// `kind` names it.
    pub fn new(kind: &'static str, rate: Rate, cascade: Cascade) -> Self {
        const { assert!(N <= L, "a filter bank has at least a lane per channel") };
        Self {
            kind,
            rate,
            state: vec![SectionState::REST; cascade.sections().len()],
            cascade,
            wide: Wide::detect(),
        }
    }

    /// The coefficients.
    pub fn cascade(&self) -> &Cascade {
        &self.cascade
    }

    /// The `N` values of a set (a stage is handed exactly its set's).
    #[inline(always)]
    fn channels(values: &mut [f64]) -> &mut [f64; N] {
        let given = values.len();
        match values.first_chunk_mut::<N>() {
            Some(v) => v,
            None => panic!("a filter bank of {N} channels was handed {given} values"),
        }
    }
}

impl<const N: usize, const L: usize> Stage for FilterBank<N, L> {
    fn kind(&self) -> &'static str {
        self.kind
    }

    fn rate(&self) -> Rate {
        self.rate
    }

    #[inline]
    fn process(&mut self, values: &mut [f64]) {
        let x = Self::channels(values);
        let (sections, state) = (&self.cascade.sections, &mut self.state);
        // The values by copy: a local array aliases nothing, so the loops
        // keep them in registers across the sections.
        let mut input = [0.0; L];
        input[..N].copy_from_slice(x);
        let output = self.wide.run(move || {
            let mut v = input;
            run_sections(sections, state, &mut v);
            v
        });
        x.copy_from_slice(&output[..N]);
    }

    /// Section by section over the run, each section's state in registers:
    /// per row and lane the arithmetic of [`Self::process`], in its order
    /// (bit for bit). The
    /// lanes above `N` see the rows' unused values (0), as `process` feeds
    /// them, so they stay at rest and write back 0.
    fn process_rows(&mut self, rows: &mut [Row], channels: usize) {
        if L > MAX_CHANNELS || channels != N {
            for row in rows {
                self.process(&mut row[..channels]);
            }
            return;
        }
        let wide = self.wide;
        for (section, st) in self.cascade.sections.iter().zip(&mut self.state) {
            // A dispatch per section keeps each closure small enough to be
            // inlined into the function compiled for the wide unit.
            let run = &mut *rows;
            wide.run(move || run_section_on_rows::<L>(section, st, run));
        }
    }

    fn prime(&mut self, values: &mut [f64]) {
        let given = Self::channels(values);
        let mut lanes = [0.0; L];
        lanes[..N].copy_from_slice(given);
        let x = &mut lanes;
        for (section, st) in self.cascade.sections.iter().zip(&mut self.state) {
            let ([_, b1, b2], [a1, a2]) = (section.b, section.a);
            let gain = section.dc_gain();
            let channels = x.iter_mut().zip(&mut st.s0.0).zip(&mut st.s1.0);
            for ((v, s0), s1) in channels {
                // The state a constant input leaves: y = H(1)·input.
                let input = *v;
                let y = gain * input;
                *s1 = b2 * input - a2 * y;
                *s0 = b1 * input - a1 * y + *s1;
                *v = y;
            }
        }
        given.copy_from_slice(&lanes[..N]);
    }

    fn reset(&mut self) {
        self.state.fill(SectionState::REST);
    }

    fn clone_box(&self) -> Box<dyn Stage> {
        Box::new(self.clone())
    }
}

/// `cascade` at rest on `channels` channels (0 … [`MAX_CHANNELS`]), run at
/// `rate`: a [`FilterBank`] of exactly that many channels, so that its
/// loops keep a length known to the compiler, in lanes rounded up to a
/// multiple of four (one AVX register holds four).
///
/// # Panics
/// For a count above [`MAX_CHANNELS`] (a set never has one).
pub fn filter_bank(
    kind: &'static str,
    rate: Rate,
    cascade: Cascade,
    channels: usize,
) -> Box<dyn Stage> {
    macro_rules! sized {
        ($(($n:literal, $lanes:literal))*) => {
            match channels {
                $($n => Box::new(FilterBank::<$n, $lanes>::new(kind, rate, cascade)),)*
                n => panic!("a filter bank of {n} channels (at most {MAX_CHANNELS})"),
            }
        };
    }
    const _: () = assert!(MAX_CHANNELS == 16, "list every count up to MAX_CHANNELS");
    sized!((0, 0)(1, 4)(2, 4)(3, 4)(4, 4)(5, 8)(6, 8)(7, 8)(8, 8)(
        9, 12
    )(10, 12)(11, 12)(12, 12)(13, 16)(14, 16)(15, 16)(16, 16))
}

/// The anti-alias low-pass of `config` on `grid` for `channels` channels,
/// at the step rate: a Butterworth of `config.order` with its corner at
/// `corner_fraction` × the sample rate ([`butterworth_lowpass`]). `None`
/// when disabled.
pub fn anti_alias(
    config: &AntiAliasConfig,
    grid: &SampleGrid,
    channels: usize,
) -> Option<Box<dyn Stage>> {
    config.enabled.then(|| {
        let corner = config.corner_fraction * grid.sample_rate_hz();
        filter_bank(
            "anti_alias",
            Rate::Step,
            butterworth_lowpass(config.order, corner, grid.step_rate_hz()),
            channels,
        )
    })
}

/// The housing resonance of `config` ([`housing_transmissibility`]) at the
/// step rate of `grid`, for `channels` channels. `None` when disabled.
pub fn housing_resonance(
    config: &ResonanceConfig,
    grid: &SampleGrid,
    channels: usize,
) -> Option<Box<dyn Stage>> {
    config.enabled.then(|| {
        filter_bank(
            "housing_resonance",
            Rate::Step,
            Cascade::new(vec![housing_transmissibility(
                config.frequency_hz,
                config.damping_ratio,
                grid.step_rate_hz(),
            )]),
            channels,
        )
    })
}

/// The IEPE AC coupling of `config` ([`first_order_highpass`]) at the
/// sample rate of `grid`, for `channels` channels. `None` when disabled.
///
/// It runs after the decimation: the anti-alias filter and the high-pass
/// are linear and time-invariant, so their order does not matter, and the
/// corner (below half the output rate, as checked) maps exactly at either
/// rate by the prewarping; in the band kept the two responses differ by
/// less than 10⁻⁹.
pub fn iepe_high_pass(
    config: &HighPassConfig,
    grid: &SampleGrid,
    channels: usize,
) -> Option<Box<dyn Stage>> {
    config.enabled.then(|| {
        filter_bank(
            "iepe_high_pass",
            Rate::Sample,
            Cascade::new(vec![first_order_highpass(
                config.corner_hz,
                grid.sample_rate_hz(),
            )]),
            channels,
        )
    })
}

/// Butterworth low-pass of order `order` (≥ 1) with its −3 dB corner at
/// `corner_hz` (< fs/2), as ⌊N/2⌋ second-order sections
/// 1/(1 + 2·sin((2k+1)π/(2N))·s' + s'²) plus, for odd N, one 1/(1 + s').
pub fn butterworth_lowpass(order: u32, corner_hz: f64, fs_hz: f64) -> Cascade {
    let n = order.max(1);
    let mut sections: Vec<Biquad> = (0..n / 2)
        .map(|k| {
            let damping = 2.0 * (PI * f64::from(2 * k + 1) / f64::from(2 * n)).sin();
            Biquad::bilinear([1.0, 0.0, 0.0], [1.0, damping, 1.0], corner_hz, fs_hz)
        })
        .collect();
    if n % 2 == 1 {
        sections.push(Biquad::bilinear(
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            corner_hz,
            fs_hz,
        ));
    }
    Cascade::new(sections)
}

/// The exact gain of [`butterworth_lowpass`] at `f_hz` (< fs/2):
/// 1/√(1 + r^(2N)), r = tan(π·f/fs)/tan(π·fc/fs).
pub fn butterworth_gain(order: u32, corner_hz: f64, f_hz: f64, fs_hz: f64) -> f64 {
    let r = (PI * f_hz / fs_hz).tan() / (PI * corner_hz / fs_hz).tan();
    1.0 / (1.0 + r.powi(2 * order as i32)).sqrt()
}

/// First-order high-pass s'/(1 + s') with its −3 dB corner at `corner_hz`:
/// the AC coupling of an IEPE signal conditioner.
pub fn first_order_highpass(corner_hz: f64, fs_hz: f64) -> Biquad {
    Biquad::bilinear([0.0, 1.0, 0.0], [1.0, 1.0, 0.0], corner_hz, fs_hz)
}

/// The absolute-acceleration transmissibility of a base-excited single
/// degree of freedom (a housing mass on its mounting stiffness and
/// damping, driven by the support point):
/// H(s') = (1 + 2ζ·s')/(1 + 2ζ·s' + s'²), s' = s/ωn. Unity at DC,
/// √(1 + 4ζ²)/(2ζ) at the natural frequency (exact, by the prewarping),
/// falling as 2ζ·fn/f far above it.
pub fn housing_transmissibility(natural_hz: f64, damping_ratio: f64, fs_hz: f64) -> Biquad {
    let z2 = 2.0 * damping_ratio;
    Biquad::bilinear([1.0, z2, 0.0], [1.0, z2, 1.0], natural_hz, fs_hz)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FS: f64 = 51_200.0;

    #[test]
    fn butterworth_matches_its_closed_form() {
        for order in 1..=14 {
            let fc = 11_520.0;
            let lp = butterworth_lowpass(order, fc, FS);
            assert_eq!(lp.sections().len() as u32, order.div_ceil(2));
            assert!((lp.gain(0.0, FS) - 1.0).abs() < 1e-12);
            assert!((lp.gain(fc, FS) - 0.5f64.sqrt()).abs() < 1e-12, "{order}");
            for f in [100.0, 5_000.0, 10_000.0, 14_000.0, 20_000.0, 25_000.0] {
                let expect = butterworth_gain(order, fc, f, FS);
                let got = lp.gain(f, FS);
                assert!(
                    (got - expect).abs() < 1e-9 * expect.max(1e-6),
                    "N={order} f={f}: {got} vs {expect}"
                );
            }
        }
    }

    #[test]
    fn highpass_and_resonance_closed_forms() {
        let hp = first_order_highpass(0.5, FS);
        assert!(hp.dc_gain().abs() < 1e-15);
        assert!((hp.response(0.5, FS).norm() - 0.5f64.sqrt()).abs() < 1e-9);
        assert!((hp.response(1000.0, FS).norm() - 1.0).abs() < 1e-6);
        let (fnat, zeta) = (5_000.0, 0.03);
        let res = housing_transmissibility(fnat, zeta, FS);
        assert!((res.dc_gain() - 1.0).abs() < 1e-12);
        let peak = (1.0 + 4.0 * zeta * zeta).sqrt() / (2.0 * zeta);
        assert!((res.response(fnat, FS).norm() - peak).abs() < 1e-9 * peak);
    }

    #[test]
    fn the_high_pass_at_the_sample_rate_is_the_one_at_the_step_rate_in_band() {
        for f in [0.1, 0.5, 2.0, 100.0, 1_000.0, 11_000.0] {
            let step = first_order_highpass(0.5, FS).response(f, FS).norm();
            let sample = first_order_highpass(0.5, FS / 2.0)
                .response(f, FS / 2.0)
                .norm();
            assert!((step - sample).abs() < 1e-9, "{f} Hz: {step} vs {sample}");
        }
    }

    /// Lane `lane` of `bank` fed `x(k)` on every lane, with the other lanes
    /// fed something else, so that a mix-up between lanes shows.
    fn run_lane<const N: usize>(
        bank: &mut FilterBank<N>,
        lane: usize,
        n: usize,
        x: impl Fn(usize) -> f64,
    ) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let mut v: Vec<f64> = (0..N).map(|c| (c as f64 + 1.0) * 1e3).collect();
                v[lane] = x(k);
                bank.process(&mut v);
                v[lane]
            })
            .collect()
    }

    #[test]
    fn process_follows_the_response_on_every_lane_and_prime_is_steady() {
        let f = 6_000.0;
        let n = 40_000;
        let expect = butterworth_gain(6, 8_000.0, f, FS);
        for lane in [0, 3, 6] {
            let mut lp =
                FilterBank::<7>::new("lp", Rate::Step, butterworth_lowpass(6, 8_000.0, FS));
            let y = run_lane(&mut lp, lane, n, |k| (2.0 * PI * f * k as f64 / FS).sin());
            let peak = y[n / 2..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!((peak - expect).abs() < 2e-3 * expect, "{peak} {expect}");
        }
        let mut res = FilterBank::<3>::new(
            "res",
            Rate::Step,
            Cascade::new(vec![housing_transmissibility(5_000.0, 0.03, FS)]),
        );
        let mut v = [2.0, -1.0, 0.5];
        res.prime(&mut v);
        assert!((v[0] - 2.0).abs() < 1e-12 && (v[1] + 1.0).abs() < 1e-12);
        for _ in 0..100 {
            let mut v = [2.0, -1.0, 0.5];
            res.process(&mut v);
            assert!((v[0] - 2.0).abs() < 1e-12, "{v:?}");
            assert!((v[2] - 0.5).abs() < 1e-12, "{v:?}");
        }
        res.reset();
        let mut v = [2.0, -1.0, 0.5];
        res.process(&mut v);
        let b0 = res.cascade().sections()[0].numerator()[0];
        assert!((v[0] - 2.0 * b0).abs() < 1e-12 && (v[2] - 0.5 * b0).abs() < 1e-12);
    }

    #[test]
    fn the_lanes_above_the_channels_change_nothing() {
        let lp = butterworth_lowpass(12, 11_520.0, FS);
        let mut exact = FilterBank::<6>::new("lp", Rate::Step, lp.clone());
        let mut padded = FilterBank::<6, 8>::new("lp", Rate::Step, lp);
        for k in 0..2_000 {
            let x: Vec<f64> = (0..6).map(|c| ((k * (c + 3)) % 17) as f64 - 8.0).collect();
            let (mut a, mut b) = (x.clone(), x);
            if k == 0 {
                exact.prime(&mut a);
                padded.prime(&mut b);
            }
            exact.process(&mut a);
            padded.process(&mut b);
            assert_eq!(a, b, "step {k}");
        }
    }

    /// A run of rows gives, bit for bit, what the same values give row by
    /// row (the per-row path is the one checked against the closed forms
    /// above), across runs of different lengths and for a bank whose lanes
    /// are padded.
    #[test]
    fn a_run_of_rows_is_the_rows_one_by_one() {
        let lp = butterworth_lowpass(12, 11_520.0, FS);
        let mut by_row = FilterBank::<10, 12>::new("lp", Rate::Step, lp.clone());
        let mut by_run = FilterBank::<10, 12>::new("lp", Rate::Step, lp);
        let value = |k: usize, c: usize| ((k * 7 + c * 13) % 29) as f64 - 14.0 + 1e-3 * c as f64;
        let mut k = 0;
        for len in [1, 64, 5, 32, 63] {
            let mut rows = vec![[0.0; MAX_CHANNELS]; len];
            for row in &mut rows {
                let mut one = [0.0; 10];
                for (c, (r, o)) in row.iter_mut().zip(&mut one).enumerate() {
                    (*r, *o) = (value(k, c), value(k, c));
                }
                by_row.process(&mut one);
                *row = [0.0; MAX_CHANNELS];
                row[..10].copy_from_slice(&one);
                k += 1;
            }
            let mut run: Vec<Row> = (k - len..k)
                .map(|k| std::array::from_fn(|c| if c < 10 { value(k, c) } else { 0.0 }))
                .collect();
            by_run.process_rows(&mut run, 10);
            for (a, b) in rows.iter().zip(&run) {
                assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "run of {len}");
            }
        }
    }
}
