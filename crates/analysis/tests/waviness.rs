//! The waviness lines of the ground truth (PHYSICS.md §3, "Waviness")
//! against the model's own force law: the bearing held at its
//! gravity-loaded static offset while both rings turn at 700 and 896 rad/s
//! (quasi-static, no dynamics), its force along 45° over 4 s, and the
//! amplitude spectrum of that force. Each published line must stand where
//! the model puts it (the highest bin within one bin of it) and far above
//! the healthy bearing's spectrum there; the orders that publish no line
//! must leave the old per-roller crest rate (what the truth used to say)
//! as quiet as the healthy bearing.

use rotor_analysis::spectrum::{amplitude_spectrum, Spectrum, Window};
use rotor_model::config::{DefectLocation, DefectParams, RigConfig};
use rotor_model::frequencies::CharacteristicFrequencies;
use rotor_model::rig::Rig;
use rotor_model::sim::Simulation;
use rotor_model::DOF;

const SAMPLE_RATE_HZ: f64 = 65_536.0;
const SECONDS: f64 = 4.0;
const LP_SPEED: f64 = 700.0;
const HP_SPEED: f64 = 896.0;

/// Preset `defect` with waviness of `waves` waves of 0.2 µm at `location`
/// (`waves` = 0: healthy).
fn config(location: DefectLocation, waves: u32) -> RigConfig {
    let mut config = RigConfig::preset("defect", &[]).unwrap();
    config.defect = DefectParams {
        present: waves > 0,
        depth: 0.2e-6,
        length: 0.0,
        initial_angle: 0.3,
        location,
        waviness: waves,
    };
    config
}

/// The spectrum of the bearing force's x plus y component (a sensor at
/// 45°, so that a line along either axis shows) at the healthy rig's
/// static offset.
fn force_spectrum(location: DefectLocation, waves: u32) -> Spectrum {
    let healthy = Simulation::new(&config(location, 0));
    let (dx, dy) = healthy.rig().bearing_offset(&healthy.state()[..DOF]);
    let rig = Rig::new(&config(location, waves));
    let n = (SAMPLE_RATE_HZ * SECONDS) as usize;
    let fx: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 / SAMPLE_RATE_HZ;
            let f = rig.bearing.force(dx, dy, LP_SPEED * t, HP_SPEED * t);
            f.fx + f.fy
        })
        .collect();
    amplitude_spectrum(&fx, SAMPLE_RATE_HZ, Window::Hann).unwrap()
}

/// The bin index nearest to `f`.
fn bin(s: &Spectrum, f: f64) -> usize {
    (f / s.bin_hz).round() as usize
}

/// The index of the highest bin within three bins of `f`.
fn peak_near(s: &Spectrum, f: f64) -> usize {
    let centre = bin(s, f);
    (centre - 3..=centre + 3)
        .max_by(|&a, &b| s.amplitude[a].total_cmp(&s.amplitude[b]))
        .unwrap()
}

fn lines() -> CharacteristicFrequencies {
    CharacteristicFrequencies::new(LP_SPEED, HP_SPEED, 8, 0.058, 0.066)
}

#[test]
fn every_published_waviness_line_is_in_the_models_spectrum() {
    let f = lines();
    for location in DefectLocation::ALL {
        let healthy = force_spectrum(location, 0);
        let orders: &[u32] = match location {
            DefectLocation::Inner => &[7, 8, 9, 15],
            DefectLocation::Outer => &[7, 9, 16],
            DefectLocation::Roller => &[4, 6],
        };
        for &waves in orders {
            let published = f.waviness_lines(location, waves);
            assert!(!published.as_slice().is_empty(), "{location:?} N = {waves}");
            let wavy = force_spectrum(location, waves);
            for &line in published.as_slice() {
                let peak = peak_near(&wavy, line);
                let rise = 20.0 * (wavy.amplitude[peak] / healthy.amplitude_at(line)).log10();
                eprintln!(
                    "{location:?} N = {waves}: line {line:.2} Hz, peak {:.2} Hz, {rise:+.1} dB over healthy",
                    wavy.freqs_hz[peak]
                );
                assert!(
                    peak.abs_diff(bin(&wavy, line)) <= 1,
                    "{location:?} N = {waves}: line {line:.2} Hz, peak at {:.2} Hz",
                    wavy.freqs_hz[peak]
                );
                assert!(rise >= 20.0, "{location:?} N = {waves}: {rise:.1} dB");
            }
        }
    }
}

#[test]
fn orders_that_publish_no_line_leave_the_crest_rate_quiet() {
    // The old truth: N·|fL − fc|, N·|fH − fc|, N·fs per roller crest.
    let f = lines();
    let cases = [
        (DefectLocation::Inner, 5, 5.0 * (f.cage_hz - f.lp_hz)),
        (DefectLocation::Outer, 3, 3.0 * (f.hp_hz - f.cage_hz)),
        (DefectLocation::Roller, 5, 5.0 * f.roller_spin_hz),
        (DefectLocation::Roller, 7, 7.0 * f.roller_spin_hz),
    ];
    for (location, waves, crest_rate) in cases {
        assert!(f.waviness_lines(location, waves).as_slice().is_empty());
        let healthy = force_spectrum(location, 0);
        let wavy = force_spectrum(location, waves);
        // A published order of the same depth, for scale.
        let reference = match location {
            DefectLocation::Roller => (4, 4.0 * f.roller_spin_hz + f.cage_hz),
            DefectLocation::Inner => (7, f.inner_defect_hz + f.lp_hz),
            DefectLocation::Outer => (9, f.hp_hz + f.outer_defect_hz),
        };
        let scale = force_spectrum(location, reference.0).amplitude_at(reference.1);
        let mut candidates = vec![crest_rate];
        if location == DefectLocation::Roller {
            candidates.extend([crest_rate + f.cage_hz, crest_rate - f.cage_hz]);
        }
        for c in candidates {
            let excess = (wavy.amplitude_at(c) - healthy.amplitude_at(c)).abs();
            eprintln!(
                "{location:?} N = {waves}: at {c:.2} Hz {:.1} dB below the published N = {} line",
                20.0 * (scale / excess.max(1e-300)).log10(),
                reference.0
            );
            assert!(
                excess < 1e-3 * scale,
                "{location:?} N = {waves} at {c:.2} Hz"
            );
        }
    }
}
