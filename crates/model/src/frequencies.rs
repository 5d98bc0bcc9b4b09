//! Characteristic frequencies of the inter-shaft bearing (PHYSICS.md §3), Hz.

use crate::config::DefectLocation;
use serde::Serialize;

/// The bearing's characteristic lines at one pair of speeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CharacteristicFrequencies {
    /// LP rotation fL.
    pub lp_hz: f64,
    /// HP rotation fH.
    pub hp_hz: f64,
    /// Cage fc = (ri·fL + ro·fH)/(ri + ro).
    pub cage_hz: f64,
    /// Inner-ring defect passing fi = Nb·|fL − fc|.
    pub inner_defect_hz: f64,
    /// Outer-ring defect passing fo = Nb·|fH − fc|.
    pub outer_defect_hz: f64,
    /// Varying compliance (roller passing in the fixed frame) fvc = Nb·fc.
    pub varying_compliance_hz: f64,
    /// A roller's spin relative to the cage,
    /// fs = ri·ro·|fH − fL|/((ri + ro)·rr), rr = (ro − ri)/2.
    pub roller_spin_hz: f64,
    /// Roller defect: the spot meets a race twice per spin, 2·fs.
    pub roller_defect_hz: f64,
    /// The roller count Nb the lines are for.
    #[serde(skip)]
    pub rollers: u32,
}

/// The lines a defect makes in a fixed sensor's spectrum, Hz: at most
/// [`DefectLines::CAPACITY`] (a waviness order meets at most three of the
/// roller count's conditions, and only with a single roller), possibly none.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefectLines {
    hz: [f64; Self::CAPACITY],
    len: usize,
}

impl DefectLines {
    /// The most lines a set holds.
    pub const CAPACITY: usize = 3;

    /// One line.
    pub fn one(hz: f64) -> Self {
        let mut lines = Self::default();
        lines.push(hz);
        lines
    }

    /// The lines, in the order of their formulas.
    pub fn as_slice(&self) -> &[f64] {
        &self.hz[..self.len]
    }

    /// The first line, 0 when there is none (the truth's convention for
    /// "no line").
    pub fn first_or_zero(&self) -> f64 {
        self.as_slice().first().copied().unwrap_or(0.0)
    }

    /// Add a line (a full set keeps its lines: no caller makes more).
    fn push(&mut self, hz: f64) {
        if self.len < Self::CAPACITY {
            self.hz[self.len] = hz;
            self.len += 1;
        }
    }
}

impl CharacteristicFrequencies {
    /// From the rotor speeds (rad/s) and the bearing's geometry, rolling
    /// without slip (the kinematic lines).
    pub fn new(lp_rad_s: f64, hp_rad_s: f64, rollers: u32, ri: f64, ro: f64) -> Self {
        Self::slipping(lp_rad_s, hp_rad_s, rollers, ri, ro, 0.0)
    }

    /// The lines of a cage that rolls `mean_slip` (a fraction) slower over
    /// the inner ring than without slip (PHYSICS.md §3, "Slip"):
    /// fc' = fc − s̄·(fc − fL), and the roller's spin relative to the cage,
    /// which rolls on the inner race, fs' = (1 − s̄)·fs; every line follows
    /// from these. `mean_slip` = 0 gives the kinematic lines exactly.
    pub fn slipping(
        lp_rad_s: f64,
        hp_rad_s: f64,
        rollers: u32,
        ri: f64,
        ro: f64,
        mean_slip: f64,
    ) -> Self {
        let tau = std::f64::consts::TAU;
        let (fl, fh) = (lp_rad_s / tau, hp_rad_s / tau);
        let nb = f64::from(rollers);
        let rolling = (ri * fl + ro * fh) / (ri + ro);
        let fc = rolling - mean_slip * (rolling - fl);
        let roller_radius = 0.5 * (ro - ri);
        let fs = (1.0 - mean_slip) * ri * ro * (fh - fl).abs() / ((ri + ro) * roller_radius);
        Self {
            lp_hz: fl,
            hp_hz: fh,
            cage_hz: fc,
            inner_defect_hz: nb * (fl - fc).abs(),
            outer_defect_hz: nb * (fh - fc).abs(),
            varying_compliance_hz: nb * fc,
            roller_spin_hz: fs,
            roller_defect_hz: 2.0 * fs,
            rollers,
        }
    }

    /// The lines a fixed sensor sees from waviness of `waves` waves at
    /// `location` (PHYSICS.md §3, "Waviness"): the rollers together pass
    /// only the wave orders the roller count lets through. Inner ring,
    /// N = j·Nb ∓ 1: |j·fi ± fL| (signed rates: Nb·(fc − fL)·j + fL for
    /// N = j·Nb − 1); N = j·Nb: j·fi (the stiffness varies under the load).
    /// Outer ring likewise with fo and fH. A wavy roller meets the two
    /// races half a turn apart, so odd N cancel; even N give N·fs ± fc.
    /// Every other order gives no line (an empty set).
    pub fn waviness_lines(&self, location: DefectLocation, waves: u32) -> DefectLines {
        let mut lines = DefectLines::default();
        let rollers = self.rollers;
        let n = i64::from(waves);
        match location {
            DefectLocation::Inner | DefectLocation::Outer => {
                let ring_hz = match location {
                    DefectLocation::Inner => self.lp_hz,
                    _ => self.hp_hz,
                };
                // Roller passing rate over the ring, signed: Nb·(fc − f_ring).
                let passing = f64::from(rollers) * (self.cage_hz - ring_hz);
                let nb = i64::from(rollers);
                // N = j·Nb − 1: the force turns at j·passing + f_ring;
                // N = j·Nb + 1: at −j·passing + f_ring (j = 0: N = 1, the
                // ring's eccentricity at f_ring); N = j·Nb: j·passing.
                if (n + 1) % nb == 0 {
                    lines.push((((n + 1) / nb) as f64 * passing + ring_hz).abs());
                }
                if (n - 1) % nb == 0 {
                    lines.push((ring_hz - ((n - 1) / nb) as f64 * passing).abs());
                }
                if n % nb == 0 {
                    lines.push(((n / nb) as f64 * passing).abs());
                }
            }
            DefectLocation::Roller => {
                if waves.is_multiple_of(2) {
                    let spin = f64::from(waves) * self.roller_spin_hz;
                    lines.push(spin + self.cage_hz);
                    lines.push((spin - self.cage_hz).abs());
                }
            }
        }
        lines
    }

    /// The lines of a defect at `location`: its one line ([`Self::defect_line_hz`])
    /// for a local defect (`waves` = 0), else those of waviness.
    pub fn defect_lines(&self, location: DefectLocation, waves: u32) -> DefectLines {
        match waves {
            0 => DefectLines::one(self.defect_line_hz(location)),
            n => self.waviness_lines(location, n),
        }
    }

    /// The line a defect at `location` makes: fi, fo or 2·fs.
    pub fn defect_line_hz(&self, location: DefectLocation) -> f64 {
        match location {
            DefectLocation::Inner => self.inner_defect_hz,
            DefectLocation::Outer => self.outer_defect_hz,
            DefectLocation::Roller => self.roller_defect_hz,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formulas_agree_with_their_second_forms() {
        // docs/PHYSICS.md gives fi and fo twice: Nb·|fL − fc| = Nb·ro·|fH − fL|/(ri+ro).
        let (ri, ro, nb) = (0.058, 0.066, 8);
        let f = CharacteristicFrequencies::new(600.0, 768.0, nb, ri, ro);
        let fl = 600.0 / std::f64::consts::TAU;
        let fh = 768.0 / std::f64::consts::TAU;
        let fi = 8.0 * ro * (fh - fl).abs() / (ri + ro);
        let fo = 8.0 * ri * (fh - fl).abs() / (ri + ro);
        assert!((f.inner_defect_hz - fi).abs() < 1e-12 * fi);
        assert!((f.outer_defect_hz - fo).abs() < 1e-12 * fo);
        // fi + fo = Nb·|fH − fL| for co-rotating rings.
        assert!((f.inner_defect_hz + f.outer_defect_hz - 8.0 * (fh - fl)).abs() < 1e-9);
    }

    #[test]
    fn roller_lines_follow_the_kinematics() {
        // The fs = ri·ro·|fH − fL|/((ri+ro)·rr) equals PHYSICS.md
        // §3's spin relative to the cage, 2·ri·ro·|fH − fL|/(ro² − ri²), and
        // with the outer ring still reduces to the textbook ball-spin
        // frequency D/(2d)·fL·(1 − (d/D)²) (d roller diameter, D pitch
        // diameter).
        let (ri, ro) = (0.058, 0.066);
        let f = CharacteristicFrequencies::new(700.0, 896.0, 8, ri, ro);
        let (fl, fh) = (700.0 / std::f64::consts::TAU, 896.0 / std::f64::consts::TAU);
        let spin = 2.0 * ri * ro * (fh - fl) / (ro * ro - ri * ri);
        assert!((f.roller_spin_hz - spin).abs() < 1e-12 * spin);
        assert!((f.roller_defect_hz - 2.0 * spin).abs() < 1e-12 * spin);
        assert!(
            (f.roller_spin_hz - 240.75).abs() < 0.01,
            "{}",
            f.roller_spin_hz
        );
        let still = CharacteristicFrequencies::new(100.0, 0.0, 10, 0.04, 0.06);
        let (d, pitch) = (0.02, 0.10);
        let fl = 100.0 / std::f64::consts::TAU;
        let textbook = pitch / (2.0 * d) * fl * (1.0 - (d / pitch).powi(2));
        assert!((still.roller_spin_hz - textbook).abs() < 1e-12 * textbook);
        assert_eq!(f.defect_line_hz(DefectLocation::Inner), f.inner_defect_hz);
        assert_eq!(f.defect_line_hz(DefectLocation::Outer), f.outer_defect_hz);
        assert_eq!(f.defect_line_hz(DefectLocation::Roller), f.roller_defect_hz);
    }

    #[test]
    fn waviness_lines_are_the_orders_the_rollers_pass() {
        // Hand-computed for preset `defect` at 700 rad/s (PHYSICS.md §3
        // example: fL 111.41, fH 142.60, fc 128.01, fi 132.83, fo 116.73,
        // fs 240.75 Hz), Nb = 8.
        let f = CharacteristicFrequencies::new(700.0, 896.0, 8, 0.058, 0.066);
        let (fl, fh, fc) = (f.lp_hz, f.hp_hz, f.cage_hz);
        let (fi, fo, fs) = (f.inner_defect_hz, f.outer_defect_hz, f.roller_spin_hz);
        let lines = |location, n| f.waviness_lines(location, n).as_slice().to_vec();
        let close = |got: Vec<f64>, want: &[f64]| {
            assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() < 1e-9 * w.max(1.0), "{got:?} vs {want:?}");
            }
        };
        // Inner: N = 7 = Nb − 1 → fi + fL (244.24 Hz), N = 9 → fi − fL,
        // N = 8 → fi, N = 15 → 2fi + fL, N = 17 → 2fi − fL; N = 5: none.
        assert!((fi + fl - 244.24).abs() < 0.01, "{}", fi + fl);
        close(lines(DefectLocation::Inner, 7), &[fi + fl]);
        close(lines(DefectLocation::Inner, 9), &[fi - fl]);
        close(lines(DefectLocation::Inner, 8), &[fi]);
        close(lines(DefectLocation::Inner, 15), &[2.0 * fi + fl]);
        close(lines(DefectLocation::Inner, 17), &[2.0 * fi - fl]);
        close(lines(DefectLocation::Inner, 5), &[]);
        // Outer: the rollers pass the outer ring backwards (fc < fH), so
        // N = 7 → fH − fo, N = 9 → fH + fo, N = 16 → 2fo.
        close(lines(DefectLocation::Outer, 7), &[fh - fo]);
        close(lines(DefectLocation::Outer, 9), &[fh + fo]);
        close(lines(DefectLocation::Outer, 16), &[2.0 * fo]);
        close(lines(DefectLocation::Outer, 3), &[]);
        // Roller: even N at N·fs ± fc, odd N cancel between the races.
        close(
            lines(DefectLocation::Roller, 4),
            &[4.0 * fs + fc, 4.0 * fs - fc],
        );
        close(lines(DefectLocation::Roller, 5), &[]);
        assert_eq!(
            f.waviness_lines(DefectLocation::Roller, 5).first_or_zero(),
            0.0
        );
        // One roller: N = 2 meets N = j·Nb − 1, j·Nb + 1 and j·Nb at once.
        let single = CharacteristicFrequencies::new(700.0, 896.0, 1, 0.058, 0.066);
        assert_eq!(
            single
                .waviness_lines(DefectLocation::Inner, 2)
                .as_slice()
                .len(),
            3
        );
    }

    #[test]
    fn mean_slip_slows_the_cage_over_the_inner_ring() {
        // fc' = fc − s̄(fc − fL): fi' = (1 − s̄)·fi, fs' = (1 − s̄)·fs, and
        // fo' = Nb·(fH − fL)·(ri + s̄·ro)/(ri + ro); fi' + fo' = Nb·(fH − fL).
        let (ri, ro, s) = (0.058, 0.066, 0.02);
        let kin = CharacteristicFrequencies::new(700.0, 896.0, 8, ri, ro);
        let slip = CharacteristicFrequencies::slipping(700.0, 896.0, 8, ri, ro, s);
        let d = kin.hp_hz - kin.lp_hz;
        assert!((slip.inner_defect_hz - (1.0 - s) * kin.inner_defect_hz).abs() < 1e-9);
        assert!((slip.roller_spin_hz - (1.0 - s) * kin.roller_spin_hz).abs() < 1e-9);
        let fo = 8.0 * d * (ri + s * ro) / (ri + ro);
        assert!(
            (slip.outer_defect_hz - fo).abs() < 1e-9,
            "{}",
            slip.outer_defect_hz
        );
        assert!((slip.inner_defect_hz + slip.outer_defect_hz - 8.0 * d).abs() < 1e-9);
        assert_eq!(
            CharacteristicFrequencies::slipping(700.0, 896.0, 8, ri, ro, 0.0),
            kin
        );
    }

    #[test]
    fn stationary_outer_ring_gives_textbook_ballpass() {
        // Outer ring fixed: fi = Nb/2·fL·(1 + d/D) with d = ro − ri, D = ri + ro.
        let (ri, ro) = (0.04, 0.06);
        let f = CharacteristicFrequencies::new(100.0, 0.0, 10, ri, ro);
        let fl = 100.0 / std::f64::consts::TAU;
        let expected = 10.0 / 2.0 * fl * (1.0 + (ro - ri) / (ri + ro));
        assert!((f.inner_defect_hz - expected).abs() < 1e-12 * expected);
        assert!((f.cage_hz - fl * ri / (ri + ro)).abs() < 1e-12);
    }
}
