//! Characteristic frequencies of the inter-shaft bearing (PHYSICS.md §3), Hz.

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
}

impl CharacteristicFrequencies {
    /// From the rotor speeds (rad/s) and the bearing's geometry.
    pub fn new(lp_rad_s: f64, hp_rad_s: f64, rollers: u32, ri: f64, ro: f64) -> Self {
        let tau = std::f64::consts::TAU;
        let (fl, fh) = (lp_rad_s / tau, hp_rad_s / tau);
        let nb = f64::from(rollers);
        let fc = (ri * fl + ro * fh) / (ri + ro);
        Self {
            lp_hz: fl,
            hp_hz: fh,
            cage_hz: fc,
            inner_defect_hz: nb * (fl - fc).abs(),
            outer_defect_hz: nb * (fh - fc).abs(),
            varying_compliance_hz: nb * fc,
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
