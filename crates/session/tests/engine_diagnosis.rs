//! What each realism level demands of a diagnosis method (README "Realism
//! levels"): preset `defect` at 700 rad/s, 1 s settling, 4 s recorded,
//! every housing accelerometer channel, at `paper`, `lab` and `engine`.
//! Two procedures (`rotor_analysis::procedure`): *plain*, the squared
//! envelope in the fixed 4–6 kHz band; *full*, cepstral pre-whitening and
//! the kurtogram-chosen band. fi is where the slipping cage puts it (the
//! truth's `slipping_defect_lines`), not its kinematic value.
//!
//! The bars, stated before measuring, from the physics of each level:
//! - `paper` and `lab`: nothing masks the bearing in 4–6 kHz (no tone
//!   there, the lab's flow noise falls above its 3 kHz corner), so the
//!   textbook's first step works: plain ≥ 10 dB on every channel.
//! - `lab`: the full procedure, which flattens the spectrum and re-chooses
//!   the band, loses no channel either: full ≥ 10 dB on every channel.
//! - `paper`: the full procedure keeps fi as well, full ≥ 10 dB on every
//!   channel: without slip the impacts are strictly periodic, discrete
//!   lines, but pre-whitening sets only their magnitudes to one and keeps
//!   their phases, and a flat comb with the phases of an impulse train is
//!   still an impulse train at fi.
//! - `engine`: blade-passing and gear-mesh tones sit inside 4–6 kHz and
//!   flow noise passes the casing modes, so plain < 6 dB on every
//!   channel; removing the deterministic part and choosing the band bring
//!   fi back to ≥ 10 dB on at least one channel.
//!
//! Run with `-- --nocapture` for the table per level and channel.

use rotor_analysis::procedure::{full_procedure, plain_height_db};

mod common;
use common::{housing_signals, HOUSING_CHANNELS as CHANNELS};

/// fi's height over its floor by the plain and the full procedure on each
/// housing channel at `realism`, printed as the README's table rows.
fn heights(realism: &str) -> Vec<(f64, f64)> {
    let (signals, fs, truth) = housing_signals(&[("realism", realism)]);
    let fi = truth.slipping_defect_lines.as_slice()[0];
    let kinematic = truth.defect_line_hz;
    eprintln!(
        "{realism}: fi {fi:.2} Hz (kinematic {kinematic:.2} Hz, mean slip {:.2} %)",
        100.0 * truth.mean_slip
    );
    if realism != "paper" {
        assert!((0.005..=0.03).contains(&truth.mean_slip));
        assert!(kinematic - fi > 0.25, "the line sits a bin or more off");
    }
    CHANNELS
        .iter()
        .zip(&signals)
        .map(|(name, x)| {
            let plain = plain_height_db(x, fs, (4_000.0, 6_000.0), fi)
                .unwrap()
                .unwrap();
            // The kurtogram up to the anti-alias corner (0.45·fs, 11.52 kHz).
            let full = full_procedure(x, fs, 800.0, 0.45 * fs, fi).unwrap();
            let height = full.height_db.unwrap();
            eprintln!(
                "| {realism} | {name} | {plain:.1} dB | {height:.1} dB ({:.0}–{:.0} Hz) |",
                full.band.low_hz, full.band.high_hz
            );
            (plain, height)
        })
        .collect()
}

#[test]
fn engine_hides_fi_from_the_plain_envelope_and_not_from_the_full_procedure() {
    let h = heights("engine");
    for (name, (plain, _)) in CHANNELS.iter().zip(&h) {
        assert!(*plain < 6.0, "{name}: plain {plain:.1} dB");
    }
    let best_full = h.iter().map(|(_, f)| *f).fold(f64::MIN, f64::max);
    assert!(
        best_full >= 10.0,
        "full procedure at best {best_full:.1} dB"
    );
}

#[test]
fn paper_and_lab_give_fi_to_the_plain_envelope_and_to_the_full_procedure() {
    for realism in ["paper", "lab"] {
        for (name, (plain, full)) in CHANNELS.iter().zip(heights(realism)) {
            assert!(plain >= 10.0, "{realism} {name}: plain {plain:.1} dB");
            assert!(full >= 10.0, "{realism} {name}: full {full:.1} dB");
        }
    }
}
