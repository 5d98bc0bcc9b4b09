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
}

impl CharacteristicFrequencies {
    /// From the rotor speeds (rad/s) and the bearing's geometry.
    pub fn new(lp_rad_s: f64, hp_rad_s: f64, rollers: u32, ri: f64, ro: f64) -> Self {
        let tau = std::f64::consts::TAU;
        let (fl, fh) = (lp_rad_s / tau, hp_rad_s / tau);
        let nb = f64::from(rollers);
        let fc = (ri * fl + ro * fh) / (ri + ro);
        let roller_radius = 0.5 * (ro - ri);
        let fs = ri * ro * (fh - fl).abs() / ((ri + ro) * roller_radius);
        Self {
            lp_hz: fl,
            hp_hz: fh,
            cage_hz: fc,
            inner_defect_hz: nb * (fl - fc).abs(),
            outer_defect_hz: nb * (fh - fc).abs(),
            varying_compliance_hz: nb * fc,
            roller_spin_hz: fs,
            roller_defect_hz: 2.0 * fs,
        }
    }

    /// The lowest line of waviness of `waves` waves at `location`: each
    /// roller meets a wave crest at waves·|fL − fc| (inner ring), waves·|fH −
    /// fc| (outer ring) or, a wavy roller, each race meets a crest at
    /// waves·fs. (The rollers together excite its harmonics that the roller
    /// count lets through: PHYSICS.md §3.)
    pub fn waviness_line_hz(&self, location: DefectLocation, waves: u32) -> f64 {
        let n = f64::from(waves);
        match location {
            DefectLocation::Inner => n * (self.lp_hz - self.cage_hz).abs(),
            DefectLocation::Outer => n * (self.hp_hz - self.cage_hz).abs(),
            DefectLocation::Roller => n * self.roller_spin_hz,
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
    fn waviness_lines_are_wave_counts_of_the_per_roller_rates() {
        // N waves on the inner ring meet a roller N·|fL − fc| times a
        // second: with N = Nb that is fi, on the outer ring fo; a wavy
        // roller meets each race N·fs times.
        let (ri, ro) = (0.058, 0.066);
        let f = CharacteristicFrequencies::new(700.0, 896.0, 8, ri, ro);
        let inner = f.waviness_line_hz(DefectLocation::Inner, 8);
        let outer = f.waviness_line_hz(DefectLocation::Outer, 8);
        assert!((inner - f.inner_defect_hz).abs() < 1e-9 * inner);
        assert!((outer - f.outer_defect_hz).abs() < 1e-9 * outer);
        let roller = f.waviness_line_hz(DefectLocation::Roller, 5);
        assert!((roller - 5.0 * f.roller_spin_hz).abs() < 1e-12 * roller);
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
