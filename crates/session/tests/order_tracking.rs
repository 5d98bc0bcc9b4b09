//! Varying speed (issue 15, item 5): over the shipped ±15 % run-up of 4 s
//! (`config/scenarios/runup_15pct.yaml`, preset `defect` at realism `lab`,
//! 595 → 805 rad/s) the defect's line fi sweeps 0.85·fi … 1.15·fi, so
//! the plain squared envelope spectrum in the fixed 4–6 kHz band spreads
//! it over far more than 20 bins; computed order tracking from the
//! keyphasors' pulses (`rotor_analysis::order`, the squared envelope of
//! the same band resampled by an angle) gives it back as one line whose
//! centre (read between bins, `rotor_analysis::tracked::line_centre`) is
//! within one order bin of fi's order, 10 dB or more over its floor, on
//! every housing channel. The angle is that between the two shafts (HP minus
//! LP, from both keyphasors): the rollers pass the inner ring's defect
//! Nb·ro/(ri + ro) times a turn of it, whereas over the LP shaft alone the
//! order wanders with the HP speed's own fluctuation, amplified by
//! λ/(λ − 1) = 4.6 (printed, not held). The pulses are read from the
//! rig's keyphasor channels (`/rig/keyphasor`, with `lab`'s timing
//! jitter), checked against the instants the shafts' angles pass each
//! turn. The same run-up at `engine` needs the full procedure in the
//! angle domain (the last test). Run with `-- --nocapture` for the
//! figures per channel (README "Varying speed").

use rotor_analysis::band::squared_envelope_spectrum;
use rotor_analysis::order::{
    order_tracked_envelope_spectrum, pulse_times, pulses_from_angles, ShaftAngle,
};
use rotor_analysis::procedure::{height_over_floor_db, FLOOR_EXCLUDE_HZ, FLOOR_SPAN_HZ};
use rotor_analysis::spectrum::Spectrum;
use rotor_analysis::tracked::{line_centre, order_tracked_full_procedure};
use rotor_scenario::GroundTruth;

mod common;
use common::{ScenarioRig, HOUSING_CHANNELS as CHANNELS};

/// What a run of a scenario gives after `settle` seconds: the six housing
/// accelerometer signals, their rate and first sample's time, the LP and
/// HP keyphasors' pulse times, and the truth every 1 ms.
struct Run {
    signals: [Vec<f64>; 6],
    sample_rate_hz: f64,
    start_s: f64,
    pulses: [Vec<f64>; 2],
    truths: Vec<GroundTruth>,
    rollers: u32,
}

fn run(scenario: &str, settle: f64, overrides: &[(&str, &str)]) -> Run {
    let ScenarioRig {
        setup,
        mut sim,
        mut runner,
        mut bank,
    } = ScenarioRig::load_with(scenario, overrides);
    let settle_steps = sim.steps_for(settle);
    let truth_every = sim.steps_for(0.001);
    let mut out = Run {
        signals: Default::default(),
        sample_rate_hz: bank.sample_rate_hz(),
        start_s: f64::NAN,
        pulses: Default::default(),
        truths: Vec::new(),
        rollers: setup.rig.bearing.rollers,
    };
    let (mut angles, mut angles_from) = ([Vec::new(), Vec::new()], f64::NAN);
    let mut keyphasor: [Vec<f64>; 2] = Default::default();
    while !runner.finished(&sim) {
        runner.step(&mut sim).unwrap();
        let frame = bank.push(sim.last_step_start(), sim.rig());
        if sim.steps() <= settle_steps {
            continue;
        }
        if angles[0].is_empty() {
            angles_from = sim.time();
        }
        let k = sim.drive.at(sim.time());
        angles[0].push(k.lp.angle);
        angles[1].push(k.hp.angle);
        if sim.steps().is_multiple_of(truth_every) {
            out.truths.push(GroundTruth::of(&sim));
        }
        if let Some(frame) = frame {
            if out.signals[0].is_empty() {
                out.start_s = frame.time;
            }
            for (housing, axes) in frame.accel.iter().enumerate() {
                for (axis, v) in axes.iter().enumerate() {
                    out.signals[2 * housing + axis].push(*v);
                }
            }
            for (rotor, v) in frame.keyphasor.iter().enumerate() {
                keyphasor[rotor].push(*v);
            }
        }
    }
    // The pulses as a diagnosis method gets them: read from the keyphasor
    // channels (with `lab`'s timing jitter). They must be the shaft's own
    // turns to within that jitter.
    let rate = out.sample_rate_hz;
    out.pulses = keyphasor.map(|v| pulse_times(&v, rate, out.start_s, 0.5));
    let exact = angles.map(|a| pulses_from_angles(&a, angles_from, sim.dt()));
    for (read, exact) in out.pulses.iter().zip(&exact) {
        let first = exact.partition_point(|t| *t < read[0] - 1e-3);
        let worst = read
            .iter()
            .zip(&exact[first..])
            .map(|(r, e)| (r - e).abs())
            .fold(0.0, f64::max);
        assert!(
            read.len() > 100 && worst < 20e-6,
            "{} pulses, worst {worst} s",
            read.len()
        );
    }
    out
}

/// fi in an order spectrum: the largest bin within 5 % of its order and
/// its offset, the line's centre between bins (`line_centre`) and its
/// offset, in bins; its height over the bins 1–10 Hz away (the plain
/// procedure's floor, in orders of the reference's mean rate `mean_hz`);
/// the amplitudes of the five bins around the largest.
struct Line {
    largest_bin_off: f64,
    centre_off: f64,
    height_db: f64,
    around: Vec<f64>,
}

fn read_line(s: &Spectrum, order: f64, mean_hz: f64) -> Line {
    let (exclude, span) = (FLOOR_EXCLUDE_HZ / mean_hz, FLOOR_SPAN_HZ / mean_hz);
    let peak = (1..s.amplitude.len())
        .filter(|&i| (s.freqs_hz[i] - order).abs() < 0.05 * order)
        .max_by(|&i, &j| s.amplitude[i].total_cmp(&s.amplitude[j]))
        .unwrap();
    let (centre, _) = line_centre(s, s.freqs_hz[peak], 0.5 * s.bin_hz).unwrap();
    let height = s
        .line_over_background(s.freqs_hz[peak], exclude, span)
        .unwrap();
    Line {
        largest_bin_off: (s.freqs_hz[peak] - order) / s.bin_hz,
        centre_off: (centre - order) / s.bin_hz,
        height_db: 20.0 * height.log10(),
        around: s.amplitude[peak - 2..=peak + 2].to_vec(),
    }
}

impl Run {
    /// fi where the slipping cage puts it at the truth `t`.
    fn fi(t: &GroundTruth) -> f64 {
        t.slipping_defect_lines.as_slice()[0]
    }

    /// The bins of the plain (time) spectrum that fi sweeps over the ramp,
    /// from the truth at its start and its end, and their width, Hz.
    fn spread_bins(&self) -> (f64, f64) {
        let (first, last) = (self.truths[0], self.truths[self.truths.len() - 1]);
        let bin_hz = self.sample_rate_hz / self.signals[0].len() as f64;
        eprintln!(
            "fi {:.2} → {:.2} Hz: over {:.0} bins of {bin_hz:.3} Hz",
            Self::fi(&first),
            Self::fi(&last),
            (Self::fi(&last) - Self::fi(&first)) / bin_hz
        );
        ((Self::fi(&last) - Self::fi(&first)) / bin_hz, bin_hz)
    }

    /// The mid-ramp fi, Hz.
    fn mid_fi(&self) -> f64 {
        0.5 * (Self::fi(&self.truths[0]) + Self::fi(&self.truths[self.truths.len() - 1]))
    }

    /// Turns of `angle` (rad) over the truths (1 ms apart, well under a
    /// turn of any angle here), either way round.
    fn turns(&self, angle: &dyn Fn(&GroundTruth) -> f64) -> f64 {
        let tau = std::f64::consts::TAU;
        let mut turns = 0.0;
        for w in self.truths.windows(2) {
            // The step wrapped to (−π, π].
            turns += ((angle(&w[1]) - angle(&w[0]) + 0.5 * tau).rem_euclid(tau) - 0.5 * tau) / tau;
        }
        turns.abs()
    }

    /// fi's order over the turns of `angle` as the model's kinematics make
    /// it, random slip and all: the rollers that pass the inner ring's
    /// defect, Nb·|Δ(φ1 − θc)|, over those turns.
    fn fi_order(&self, angle: &dyn Fn(&GroundTruth) -> f64) -> f64 {
        self.rollers as f64 * self.turns(&|t| t.lp_angle - t.cage_angle) / self.turns(angle)
    }

    /// The mean of `rate` over the truths.
    fn mean(&self, rate: &dyn Fn(&GroundTruth) -> f64) -> f64 {
        self.truths.iter().map(rate).sum::<f64>() / self.truths.len() as f64
    }

    /// The LP and HP shafts' angles from their keyphasors, and the angle
    /// between them (HP − LP).
    fn angles(&self) -> [ShaftAngle; 3] {
        let lp = ShaftAngle::from_pulses(&self.pulses[0]).unwrap();
        let hp = ShaftAngle::from_pulses(&self.pulses[1]).unwrap();
        let between = ShaftAngle::difference(&hp, &lp).unwrap();
        [lp, hp, between]
    }
}

#[test]
fn order_tracking_gives_back_the_line_a_runup_spreads() {
    let r = run("runup_15pct", 1.0, &[]);
    let fs = r.sample_rate_hz;
    let duration = r.signals[0].len() as f64 / fs;
    assert!((duration - 4.0).abs() < 0.01, "{duration} s recorded");
    // The plain spectrum's spread.
    let (spread_bins, _) = r.spread_bins();
    assert!(spread_bins > 20.0, "fi spreads over {spread_bins:.1} bins");
    let [lp, _, between] = r.angles();
    // Each reference: its angle, fi's order over it, its mean rate (Hz).
    let references = [
        (
            "LP",
            &lp,
            r.fi_order(&|t| t.lp_angle),
            r.mean(&|t| t.frequencies.lp_hz),
        ),
        (
            "HP − LP",
            &between,
            r.fi_order(&|t| t.hp_angle - t.lp_angle),
            r.mean(&|t| t.frequencies.hp_hz - t.frequencies.lp_hz),
        ),
    ];
    for (name, x) in CHANNELS.iter().zip(&r.signals) {
        let band = (4_000.0, 6_000.0);
        let plain = squared_envelope_spectrum(x, fs, band).unwrap();
        let plain_db = height_over_floor_db(&plain, r.mid_fi()).unwrap();
        eprintln!("{name}: plain, at the mean fi: {plain_db:.1} dB");
        for (reference, angle, order, mean_hz) in &references {
            // 128 samples a turn: 128 × 26.6 Hz (the slowest turn, of HP −
            // LP) is above the band's envelope rate, 4 kHz: nothing aliases.
            let tracked =
                order_tracked_envelope_spectrum(x, fs, r.start_s, angle, band, 128).unwrap();
            let line = read_line(&tracked, *order, *mean_hz);
            eprintln!(
                "  order-tracked over {reference}: fi at order {order:.4}; largest bin {:+.2} bins off, the line's centre {:+.2} bins off (bin {:.5}); {:.1} dB over its floor; bins around: {:.3?}",
                line.largest_bin_off, line.centre_off, tracked.bin_hz, line.height_db, line.around
            );
            let (off_bins, height) = (line.centre_off, line.height_db);
            if *reference == "HP − LP" {
                assert!(
                    off_bins.abs() <= 1.0,
                    "{name}: {off_bins:.2} order bins off"
                );
                assert!(height >= 10.0, "{name}: {height:.1} dB");
            }
        }
    }
}

/// At `engine` (the same run-up with `realism=engine`) the tones of the
/// blades and the gear sit in 4–6 kHz and flow noise passes the casing
/// modes, so the order-tracked envelope of the fixed band is not enough.
/// The full procedure in the angle domain (`rotor_analysis::tracked`):
/// each shaft's synchronous average taken out over its own keyphasor's
/// angle (the 29 LP blades and the 41-tooth gear on LP, the 37 HP blades
/// on HP, with their shaft-rate sidebands), the rest read back in time,
/// pre-whitened, the kurtogram's band (800 Hz … 11.52 kHz), and that
/// band's squared envelope tracked over HP − LP.
///
/// The bar, the for varying speed and the constant-speed
/// engine's for the procedure: fi's line within one order bin of fi's
/// order and ≥ 10 dB over its floor on at least one channel. What the
/// tones' random modulation (jitter 0.1–0.2, correlated over 3 turns)
/// leaves after the average, and the flow noise through the modes, set
/// how far it gets; the plain tracked figures are printed beside it.
#[test]
fn at_engine_the_full_procedure_in_the_angle_domain_gives_back_the_line() {
    let r = run("runup_15pct", 1.0, &[("realism", "engine")]);
    let fs = r.sample_rate_hz;
    let (spread_bins, _) = r.spread_bins();
    assert!(spread_bins > 20.0, "fi spreads over {spread_bins:.1} bins");
    let [lp, hp, between] = r.angles();
    let order = r.fi_order(&|t| t.hp_angle - t.lp_angle);
    let mean_hz = r.mean(&|t| t.frequencies.hp_hz - t.frequencies.lp_hz);
    let mut found = Vec::new();
    for (name, x) in CHANNELS.iter().zip(&r.signals) {
        let plain =
            order_tracked_envelope_spectrum(x, fs, r.start_s, &between, (4_000.0, 6_000.0), 128)
                .unwrap();
        let plain = read_line(&plain, order, mean_hz);
        // 1024 samples a turn of either shaft: ≥ 97 kHz at the slowest LP
        // speed, so the angle domain holds the whole 11.52 kHz band.
        let full = order_tracked_full_procedure(
            x,
            fs,
            r.start_s,
            &[&lp, &hp],
            &between,
            1024,
            128,
            (800.0, 0.45 * fs),
        )
        .unwrap();
        let line = read_line(&full.spectrum, order, mean_hz);
        eprintln!(
            "| {name} | {:+.2} bins, {:.1} dB | {:+.2} bins, {:.1} dB ({:.0}–{:.0} Hz) |",
            plain.centre_off,
            plain.height_db,
            line.centre_off,
            line.height_db,
            full.band.low_hz,
            full.band.high_hz
        );
        found.push(line.centre_off.abs() <= 1.0 && line.height_db >= 10.0);
    }
    eprintln!("fi at order {order:.4} of HP − LP (mean {mean_hz:.2} Hz)");
    assert!(
        found.iter().any(|&f| f),
        "no channel within one order bin at 10 dB"
    );
}
