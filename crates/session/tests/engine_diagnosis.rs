//! What `realism: engine` demands of a diagnosis method (README "Realism
//! levels"): preset `defect` at 700 rad/s, 1 s settling, 4 s recorded,
//! every housing accelerometer channel. The plain squared envelope in the
//! fixed 4–6 kHz band leaves fi under 6 dB over its floor on every channel;
//! cepstral pre-whitening and a kurtogram-chosen band bring it to 10 dB or
//! more on at least one. fi is where the slipping cage puts it (the
//! truth's `slipping_defect_lines`), not its kinematic value. Run with
//! `-- --nocapture` for the figures per channel.

use rotor_analysis::procedure::{full_procedure, plain_height_db};

mod common;
use common::{housing_signals, HOUSING_CHANNELS as CHANNELS};

#[test]
fn engine_hides_fi_from_the_plain_envelope_and_not_from_the_full_procedure() {
    let (signals, fs, truth) = housing_signals(&[("realism", "engine")]);
    let fi = truth.slipping_defect_lines.as_slice()[0];
    let kinematic = truth.defect_line_hz;
    eprintln!(
        "fi {fi:.2} Hz (kinematic {kinematic:.2} Hz, mean slip {:.2} %)",
        100.0 * truth.mean_slip
    );
    assert!((0.005..=0.03).contains(&truth.mean_slip));
    assert!(kinematic - fi > 0.25, "the line sits a bin or more off");
    let mut best_full = f64::MIN;
    for (name, x) in CHANNELS.iter().zip(&signals) {
        let plain = plain_height_db(x, fs, (4_000.0, 6_000.0), fi)
            .unwrap()
            .unwrap();
        // The kurtogram up to the anti-alias corner (0.45·fs, 11.52 kHz).
        let full = full_procedure(x, fs, 800.0, 0.45 * fs, fi).unwrap();
        let height = full.height_db.unwrap();
        eprintln!(
            "{name}: plain {plain:.1} dB, full {height:.1} dB (band {:.0}–{:.0} Hz, kurtosis {:.2})",
            full.band.low_hz, full.band.high_hz, full.band.kurtosis
        );
        assert!(plain < 6.0, "{name}: plain {plain:.1} dB");
        best_full = best_full.max(height);
    }
    assert!(
        best_full >= 10.0,
        "full procedure at best {best_full:.1} dB"
    );
}
