//! The sensor chains against oracles: the filters' closed-form responses
//! measured through the chains, decimation without aliasing, the ADC's
//! step and clipping, the probes' gap and range, the noise density
//! against the configured ρ² (Welch estimate), reproducibility by seed,
//! and the open stage interface.

mod common;

use common::{preset_rig, MeanSinceLast, Sum};
use realfft::RealFftPlanner;
use rotor_measurement::config::{
    AccelerometerConfig, AdcConfig, AntiAliasConfig, ProbeConfig, SensorsConfig, STANDARD_GRAVITY,
};
use rotor_measurement::grid::SampleGrid;
use rotor_measurement::sensors::adc::Adc;
use rotor_measurement::sensors::filter::butterworth_gain;
use rotor_measurement::sensors::noise::noise_sigma;
use rotor_measurement::sensors::{ChainError, Rate, SensorChain, Stage};
use rotor_measurement::SensorSet;
use std::f64::consts::PI;

const STEP_RATE: f64 = 51_200.0;
const FS: f64 = 25_600.0;

fn grid() -> SampleGrid {
    SampleGrid::new(1.0 / STEP_RATE, FS).unwrap()
}

/// An accelerometer with every stage off.
fn bare_accelerometer() -> AccelerometerConfig {
    let mut c = AccelerometerConfig::default();
    c.noise.enabled = false;
    c.high_pass.enabled = false;
    c.adc.enabled = false;
    c.housing_resonance.enabled = false;
    c
}

fn no_anti_alias() -> AntiAliasConfig {
    AntiAliasConfig {
        enabled: false,
        ..AntiAliasConfig::default()
    }
}

fn accelerometers(a: AccelerometerConfig, aa: AntiAliasConfig, seed: u64) -> SensorChain {
    let sensors = SensorsConfig {
        accelerometers: a,
        anti_alias: aa,
        seed,
        ..SensorsConfig::default()
    };
    let set = SensorSet::ACCELERATION;
    SensorChain::accelerometers(set, set.channels_of(&preset_rig()), &sensors, &grid())
}

fn probes(p: ProbeConfig, aa: AntiAliasConfig, seed: u64) -> SensorChain {
    let sensors = SensorsConfig {
        probes: p,
        anti_alias: aa,
        seed,
        ..SensorsConfig::default()
    };
    let set = SensorSet::DISPLACEMENT;
    SensorChain::probes(set, set.channels_of(&preset_rig()), &sensors, &grid())
}

/// Feeds a chain step by step from step 0, every channel the same value,
/// as the acquisition does (sample n at step n·D).
struct Driver {
    chain: SensorChain,
    step: u64,
}

impl Driver {
    fn new(chain: SensorChain) -> Self {
        Self { chain, step: 0 }
    }

    /// Feed `x` to every channel; the samples when the step is a sampling
    /// instant.
    fn feed(&mut self, x: f64) -> Option<Vec<f64>> {
        let sampling = grid().is_sampling_step(self.step);
        self.step += 1;
        let mut v = vec![x; self.chain.channels()];
        self.chain.feed(&mut v, sampling);
        sampling.then_some(v)
    }

    /// Channel `c`'s next sample, feeding `x` until there is one.
    fn sample(&mut self, c: usize, x: f64) -> f64 {
        loop {
            if let Some(v) = self.feed(x) {
                return v[c];
            }
        }
    }

    /// Channel `c`'s samples of a sine of frequency `f` (at the step rate)
    /// after `warm_up` samples: `record` of them.
    fn sine(&mut self, c: usize, f: f64, warm_up: usize, record: usize) -> Vec<f64> {
        self.scaled_sine(c, 1.0, f, warm_up, record)
    }

    /// [`Self::sine`] of amplitude `a`.
    fn scaled_sine(&mut self, c: usize, a: f64, f: f64, warm_up: usize, record: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(record);
        let mut n = 0;
        while out.len() < record {
            let x = a * (2.0 * PI * f * self.step as f64 / STEP_RATE).sin();
            if let Some(v) = self.feed(x) {
                if n >= warm_up {
                    out.push(v[c]);
                }
                n += 1;
            }
        }
        out
    }

    /// Every channel's next `samples` samples with zero input.
    fn silence(&mut self, samples: usize) -> Vec<Vec<f64>> {
        let mut out = vec![Vec::with_capacity(samples); self.chain.channels()];
        while out[0].len() < samples {
            if let Some(v) = self.feed(0.0) {
                for (o, x) in out.iter_mut().zip(v) {
                    o.push(x);
                }
            }
        }
        out
    }
}

/// Amplitude of the tone at `f` in `x` (sampled at `fs`) by projection on
/// sine and cosine, with `x`'s sample 0 at phase 0 of the input; exact
/// when the record holds whole periods.
fn tone_amplitude(x: &[f64], f: f64, fs: f64, first: usize) -> f64 {
    let (mut c, mut s) = (0.0, 0.0);
    for (n, v) in x.iter().enumerate() {
        let ph = 2.0 * PI * f * (n + first) as f64 / fs;
        c += v * ph.cos();
        s += v * ph.sin();
    }
    2.0 * c.hypot(s) / x.len() as f64
}

/// Welch estimate (Hann window, `seg` samples, no overlap) of the
/// one-sided PSD of `x` sampled at `fs`: (frequency, density) per bin.
fn welch(x: &[f64], fs: f64, seg: usize) -> Vec<(f64, f64)> {
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(seg);
    let window: Vec<f64> = (0..seg)
        .map(|n| 0.5 - 0.5 * (2.0 * PI * n as f64 / seg as f64).cos())
        .collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let mut sum = vec![0.0; seg / 2 + 1];
    let mut segments = 0;
    let mut input = fft.make_input_vec();
    let mut output = fft.make_output_vec();
    for chunk in x.chunks_exact(seg) {
        for ((i, v), w) in input.iter_mut().zip(chunk).zip(&window) {
            *i = v * w;
        }
        fft.process(&mut input, &mut output).unwrap();
        for (s, o) in sum.iter_mut().zip(&output) {
            *s += o.norm_sqr();
        }
        segments += 1;
    }
    sum.iter()
        .enumerate()
        .map(|(k, s)| {
            let one_sided = if k == 0 || k == seg / 2 { 1.0 } else { 2.0 };
            let f = k as f64 * fs / seg as f64;
            (f, one_sided * s / (segments as f64 * fs * power))
        })
        .collect()
}

/// The mean of the Welch PSD over the bins within `[lo, hi]` Hz.
fn mean_psd(x: &[f64], lo: f64, hi: f64) -> f64 {
    let bins: Vec<f64> = welch(x, FS, 1024)
        .into_iter()
        .filter(|(f, _)| (lo..=hi).contains(f))
        .map(|(_, p)| p)
        .collect();
    bins.iter().sum::<f64>() / bins.len() as f64
}

#[test]
fn anti_alias_gain_follows_the_butterworth_closed_form() {
    let aa = AntiAliasConfig::default();
    let corner = aa.corner_fraction * FS;
    assert_eq!(corner, 11_520.0);
    // In band, at the corner, and above the output Nyquist frequency
    // (12.8 kHz), where a tone at f comes out at its alias fs − f.
    for (f, alias) in [
        (1_000.0, 1_000.0),
        (8_000.0, 8_000.0),
        (corner, corner),
        (15_000.0, FS - 15_000.0),
        (20_000.0, FS - 20_000.0),
    ] {
        for c in [0, 5] {
            let mut d = Driver::new(accelerometers(bare_accelerometer(), aa, 0));
            let out = d.sine(c, f, 2_560, 25_600);
            let got = tone_amplitude(&out, alias, FS, 0);
            let expect = butterworth_gain(aa.order, corner, f, STEP_RATE);
            assert!(
                (got / expect - 1.0).abs() < 0.01,
                "channel {c}, f = {f} Hz: gain {got:e}, closed form {expect:e}"
            );
            if f == corner {
                assert!((got - 0.5f64.sqrt()).abs() < 0.005, "{got}");
            }
        }
    }
    // The stated stop band: 15 kHz (aliasing to 10.6 kHz) is more than
    // 40 dB down, 20 kHz more than 120 dB.
    assert!(butterworth_gain(12, corner, 15_000.0, STEP_RATE) < 1e-2);
    assert!(butterworth_gain(12, corner, 20_000.0, STEP_RATE) < 1e-6);
    // The probes run the same filter (on 10 µm, around the gap).
    let mut p = ProbeConfig::default();
    p.noise.enabled = false;
    let mut d = Driver::new(probes(p, aa, 0));
    let out: Vec<f64> = d
        .scaled_sine(9, 10e-6, 8_000.0, 2_560, 25_600)
        .iter()
        .map(|v| (v - p.gap) / 10e-6)
        .collect();
    let expect = butterworth_gain(aa.order, corner, 8_000.0, STEP_RATE);
    let got = tone_amplitude(&out, 8_000.0, FS, 0);
    assert!((got / expect - 1.0).abs() < 0.01, "{got} vs {expect}");
}

#[test]
fn decimation_without_the_filter_aliases_and_with_it_does_not() {
    let f = 15_000.0;
    let mut ideal = Driver::new(SensorChain::ideal_on(
        SensorSet::ACCELERATION,
        &preset_rig(),
    ));
    let folded = tone_amplitude(&ideal.sine(0, f, 0, 25_600), FS - f, FS, 0);
    assert!((folded - 1.0).abs() < 1e-9, "the ideal pick folds it whole");
    let mut plain = Driver::new(accelerometers(bare_accelerometer(), no_anti_alias(), 0));
    let folded = tone_amplitude(&plain.sine(0, f, 0, 25_600), FS - f, FS, 0);
    assert!((folded - 1.0).abs() < 1e-9);
    let aa = AntiAliasConfig::default();
    let mut filtered = Driver::new(accelerometers(bare_accelerometer(), aa, 0));
    let alias = tone_amplitude(&filtered.sine(0, f, 2_560, 25_600), FS - f, FS, 0);
    assert!(alias < 0.006, "alias at 10.6 kHz: {alias}");
}

#[test]
fn housing_resonance_and_iepe_high_pass_closed_forms() {
    let aa = no_anti_alias();
    let mut cfg = bare_accelerometer();
    cfg.housing_resonance.enabled = true;
    let r = cfg.housing_resonance;
    assert_eq!((r.frequency_hz, r.damping_ratio), (5_000.0, 0.03));
    let peak = (1.0 + 4.0 * r.damping_ratio.powi(2)).sqrt() / (2.0 * r.damping_ratio);
    let mut d = Driver::new(accelerometers(cfg, aa, 0));
    let got = tone_amplitude(&d.sine(2, 5_000.0, 2_560, 25_600), 5_000.0, FS, 0);
    assert!((got / peak - 1.0).abs() < 1e-3, "{got} vs {peak}");
    // DC passes at unity, with no start-up transient.
    let mut d = Driver::new(accelerometers(cfg, aa, 0));
    for _ in 0..1000 {
        if let Some(v) = d.feed(3.0) {
            assert!(v.iter().all(|y| (y - 3.0).abs() < 1e-9), "{v:?}");
        }
    }

    let mut cfg = bare_accelerometer();
    cfg.high_pass.enabled = true;
    let fc = cfg.high_pass.corner_hz;
    assert_eq!(fc, 0.5);
    // 4 s (two periods) after 4 s of settling (12 time constants).
    let mut d = Driver::new(accelerometers(cfg, aa, 0));
    let got = tone_amplitude(&d.sine(1, fc, 102_400, 102_400), fc, FS, 0);
    assert!((got - 0.5f64.sqrt()).abs() < 2e-3, "{got}");
    let mut d = Driver::new(accelerometers(cfg, aa, 0));
    let got = tone_amplitude(&d.sine(4, 100.0, 2_560, 25_600), 100.0, FS, 0);
    let r = 100.0 / fc; // tan ratio ≈ frequency ratio this far below fs
    assert!((got - r / (1.0 + r * r).sqrt()).abs() < 1e-4, "{got}");
    // A constant input is blocked from the first sample on (the coupling
    // starts charged).
    let mut d = Driver::new(accelerometers(cfg, aa, 0));
    assert!(d.sample(0, 3.0).abs() < 1e-12);
}

#[test]
fn adc_step_is_range_over_two_to_the_bits_and_it_clips() {
    let default = Adc::new(&AccelerometerConfig::default().adc);
    assert_eq!(default.lsb(), 10.0 / 2f64.powi(24));

    let mut cfg = bare_accelerometer();
    cfg.adc = AdcConfig {
        enabled: true,
        bits: 8,
        range_v: 5.0,
    };
    let sens = cfg.sensitivity;
    assert!((sens - 0.1 / STANDARD_GRAVITY).abs() < 1e-18);
    let lsb = 10.0 / 256.0;
    let mut d = Driver::new(accelerometers(cfg, no_anti_alias(), 0));
    // A slow ramp over ±4.5 V: every output is a whole number of steps,
    // within half a step of the input.
    let n = 20_000;
    for k in 0..n {
        let volts = -4.5 + 9.0 * k as f64 / n as f64;
        if let Some(v) = d.feed(volts / sens) {
            let code = v[0] * sens / lsb;
            assert!((code - code.round()).abs() < 1e-9, "{code}");
            assert!((v[0] * sens - volts).abs() <= 0.5 * lsb + 1e-12);
        }
    }
    assert_eq!(d.chain.clipped(0), 0);
    // Past the range the code saturates at the ends: 127 and −128 steps.
    let high = d.sample(0, 7.0 / sens);
    let low = d.sample(0, -7.0 / sens);
    assert!((high * sens - 127.0 * lsb).abs() < 1e-12, "{high}");
    assert!((low * sens + 128.0 * lsb).abs() < 1e-12, "{low}");
    assert_eq!(d.chain.clipped(0), 2);
    assert_eq!(d.chain.clipped(5), 2);
}

#[test]
fn probe_reads_gap_plus_displacement_and_clips_to_its_range() {
    let mut cfg = ProbeConfig::default();
    cfg.noise.enabled = false;
    let mut d = Driver::new(probes(cfg, AntiAliasConfig::default(), 0));
    let y = d.sample(6, 10e-6);
    assert!((y - (1.25e-3 + 10e-6)).abs() < 1e-15, "{y}");
    let mut d = Driver::new(probes(cfg, no_anti_alias(), 0));
    let far = d.sample(0, 5e-3);
    let near = d.sample(0, -5e-3);
    assert_eq!((far, near), (cfg.max_gap, cfg.min_gap));
    assert_eq!(d.chain.clipped(0), 2);
}

#[test]
fn noise_psd_is_the_configured_density_over_the_pass_band_and_above() {
    // Noise only (zero input): the output's one-sided PSD must be the
    // configured density squared, in the pass band and, the noise being
    // added after the anti-alias filter, up to the output Nyquist
    // frequency. With 128 segments of 1024 samples per channel and six
    // channels averaged, the estimate's spread is well below 1 %.
    let acc = AccelerometerConfig::default();
    let density = acc.noise.density;
    assert!((density - 5e-6 * STANDARD_GRAVITY).abs() < 1e-18);
    let mut d = Driver::new(accelerometers(acc, AntiAliasConfig::default(), 3));
    let x = d.silence(131_072);
    for (lo, hi) in [(100.0, 9_000.0), (9_000.0, 11_520.0), (11_600.0, 12_700.0)] {
        let psd = x.iter().map(|c| mean_psd(c, lo, hi)).sum::<f64>() / x.len() as f64;
        let ratio = psd / (density * density);
        eprintln!("accelerometer noise PSD / density², {lo}–{hi} Hz: {ratio:.4}");
        assert!(
            (ratio - 1.0).abs() < 0.03,
            "accelerometer PSD / ρ² = {ratio}"
        );
    }
    // The variance is σ² = ρ²·fs/2 (the IEPE high-pass takes a negligible
    // part below 1 Hz).
    let sigma = noise_sigma(density, FS);
    let var = x[0].iter().map(|v| v * v).sum::<f64>() / x[0].len() as f64;
    assert!((var / (sigma * sigma) - 1.0).abs() < 0.02, "{var}");

    let probe = ProbeConfig::default();
    let density = probe.noise.density;
    let mut d = Driver::new(probes(probe, AntiAliasConfig::default(), 3));
    let x: Vec<Vec<f64>> = d
        .silence(131_072)
        .into_iter()
        .map(|c| c.into_iter().map(|v| v - probe.gap).collect())
        .collect();
    let psd = x.iter().map(|c| mean_psd(c, 100.0, 11_520.0)).sum::<f64>() / x.len() as f64;
    let ratio = psd / (density * density);
    eprintln!("probe noise PSD / density² = {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.03, "probe PSD / ρ² = {ratio}");

    // Switched off, nothing is left but the quantization of zero.
    let mut quiet = acc;
    quiet.noise.enabled = false;
    let mut d = Driver::new(accelerometers(quiet, AntiAliasConfig::default(), 3));
    assert!(d.silence(5_000).iter().flatten().all(|y| *y == 0.0));
}

#[test]
fn noise_is_reproducible_by_seed_and_independent_between_channels() {
    let run = |seed: u64| {
        let mut d = Driver::new(accelerometers(
            AccelerometerConfig::default(),
            AntiAliasConfig::default(),
            seed,
        ));
        d.silence(4_096)
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a, b, "same seed: sample for sample");
    assert_ne!(a, c, "another seed, other noise");
    // Every channel has its own stream: their noise is uncorrelated.
    let sigma2 = a[0].iter().map(|v| v * v).sum::<f64>();
    for other in &a[1..] {
        let cross: f64 = a[0].iter().zip(other).map(|(x, y)| x * y).sum();
        assert!(
            (cross / sigma2).abs() < 0.06,
            "correlation {}",
            cross / sigma2
        );
    }
    // The streams are the positions' (rotor_model::positions).
    let streams: Vec<u64> = SensorSet::ACCELERATION
        .channels_of(&preset_rig())
        .iter()
        .map(|c| c.noise_stream)
        .collect();
    assert_eq!(streams, [10, 11, 12, 13, 14, 15]);
}

#[test]
fn a_chain_of_custom_stages_sees_every_step_and_samples_every_decimation() {
    // A running sum at the step rate and its increase per sample at the
    // sample rate: the mean of the values since the last sample (a crude
    // anti-alias filter).
    let channels = SensorSet::ACCELERATION.channels_of(&preset_rig());
    let n = channels.len();
    let stages: Vec<Box<dyn Stage>> = vec![
        Box::new(Sum(vec![0.0; n])),
        Box::new(MeanSinceLast {
            last: vec![0.0; n],
            decimation: 4.0,
        }),
    ];
    let mut chain =
        SensorChain::with_stages(SensorSet::ACCELERATION, channels.clone(), stages).unwrap();
    assert!(chain.uses_every_step());
    let kinds: Vec<&str> = chain.stages().map(|s| s.kind()).collect();
    assert_eq!(kinds, ["sum", "mean_since_last"]);
    let mut samples = Vec::new();
    for step in 0..=12_u64 {
        let mut v = vec![step as f64; n];
        let sampling = step % 4 == 0;
        chain.feed(&mut v, sampling);
        if sampling {
            samples.push(v[5]);
        }
    }
    // Samples at steps 0, 4, 8, 12: the sums 0, 10, 36, 78 over 4.
    assert_eq!(samples, [0.0, 2.5, 6.5, 10.5]);
    // A step-rate stage after a sample-rate one is refused.
    let stages: Vec<Box<dyn Stage>> = vec![
        Box::new(MeanSinceLast {
            last: vec![0.0; n],
            decimation: 4.0,
        }),
        Box::new(Sum(vec![0.0; n])),
    ];
    let e = SensorChain::with_stages(SensorSet::ACCELERATION, channels, stages).unwrap_err();
    assert_eq!(
        e,
        ChainError::StepAfterSample {
            position: 1,
            kind: "sum"
        }
    );
    assert!(e.to_string().contains("`sum`"), "{e}");
}

#[test]
fn the_default_chains_are_made_of_their_stages_in_order() {
    let sensors = SensorsConfig::default();
    let kinds = |c: &SensorChain| -> Vec<(&str, Rate)> {
        c.stages().map(|s| (s.kind(), s.rate())).collect()
    };
    assert_eq!(
        kinds(&SensorChain::from_config(
            SensorSet::ACCELERATION,
            &preset_rig(),
            &sensors,
            &grid()
        )),
        [
            ("housing_resonance", Rate::Step),
            ("anti_alias", Rate::Step),
            ("white_noise", Rate::Sample),
            ("iepe_high_pass", Rate::Sample),
            ("adc", Rate::Sample),
        ]
    );
    assert_eq!(
        kinds(&SensorChain::from_config(
            SensorSet::DISPLACEMENT,
            &preset_rig(),
            &sensors,
            &grid()
        )),
        [
            ("anti_alias", Rate::Step),
            ("offset", Rate::Sample),
            ("white_noise", Rate::Sample),
            ("range_clip", Rate::Sample),
        ]
    );
    let ideal = SensorChain::ideal_on(SensorSet::DISPLACEMENT, &preset_rig());
    assert!(!ideal.uses_every_step());
    assert_eq!(ideal.stages().count(), 0);
}
