//! The linear part of the model as matrices, M·q̈ + (C + G(ω))·q̇ + K·q = f,
//! and the gravity-loaded static equilibrium (for linearised modes).

use super::{Rig, Rotor, ShaftPoint, DOF};
use nalgebra::{DMatrix, DVector};

/// Why a static equilibrium was not found.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EquilibriumError {
    /// Newton's method did not converge.
    #[error("static equilibrium: no convergence after {iterations} Newton steps (residual {residual:.3e} N)")]
    NoConvergence {
        /// Steps taken.
        iterations: usize,
        /// Final residual norm.
        residual: f64,
    },
    /// The stiffness matrix is singular even with the bearing loaded.
    #[error("static equilibrium: the stiffness matrix is singular (is a support stiffness zero?)")]
    Singular,
}

/// The two 2×8 rows mapping q to a point's (x, y).
fn point_rows(p: &ShaftPoint) -> DMatrix<f64> {
    let mut rows = DMatrix::zeros(2, DOF);
    for i in 0..DOF {
        let mut e = [0.0; DOF];
        e[i] = 1.0;
        let (x, y) = p.of(&e);
        rows[(0, i)] = x;
        rows[(1, i)] = y;
    }
    rows
}

/// The matrices of the linear part (supports, gyroscopics, inertia).
#[derive(Debug, Clone)]
pub struct LinearParts {
    /// Mass matrix (diagonal).
    pub mass: DMatrix<f64>,
    /// Support stiffness.
    pub stiffness: DMatrix<f64>,
    /// Support damping.
    pub damping: DMatrix<f64>,
    /// Gyroscopic matrix per unit LP speed (LP rotor only).
    pub gyro_lp: DMatrix<f64>,
    /// Gyroscopic matrix per unit HP speed (HP rotor only).
    pub gyro_hp: DMatrix<f64>,
    /// Relative ring displacement (dx, dy) = D·q at the bearing.
    pub bearing_rows: DMatrix<f64>,
}

impl LinearParts {
    /// From the model.
    pub fn new(rig: &Rig) -> Self {
        let mass = DMatrix::from_diagonal(&DVector::from_row_slice(rig.mass()));
        let mut stiffness = DMatrix::zeros(DOF, DOF);
        let mut damping = DMatrix::zeros(DOF, DOF);
        for sup in rig.supports().iter() {
            let b = point_rows(&sup.point);
            let btb = b.transpose() * &b;
            stiffness += &btb * sup.stiffness;
            damping += &btb * sup.damping;
        }
        let gyro = |base: usize, jp: f64| {
            let mut g = DMatrix::zeros(DOF, DOF);
            // Row θx carries +Jp·ω·θ̇y, row θy carries −Jp·ω·θ̇x (left-hand side).
            g[(base + 2, base + 3)] = jp;
            g[(base + 3, base + 2)] = -jp;
            g
        };
        let bearing_rows = point_rows(&rig.bearing_lp) - point_rows(&rig.bearing_hp);
        Self {
            mass,
            stiffness,
            damping,
            gyro_lp: gyro(0, rig.polar[0]),
            gyro_hp: gyro(4, rig.polar[1]),
            bearing_rows,
        }
    }

    /// Stiffness added by a linear bearing of 2×2 stiffness `kb` on (dx, dy).
    pub fn bearing_stiffness(&self, kb: &[[f64; 2]; 2]) -> DMatrix<f64> {
        let k = DMatrix::from_row_slice(2, 2, &[kb[0][0], kb[0][1], kb[1][0], kb[1][1]]);
        self.bearing_rows.transpose() * k * &self.bearing_rows
    }
}

/// Static generalised forces at rest (no speed, no unbalance): supports,
/// bearing at rotor angles (`lp_angle`, `hp_angle`) and gravity.
fn static_residual(rig: &Rig, q: &[f64; DOF], lp_angle: f64, hp_angle: f64) -> [f64; DOF] {
    let mut s = [0.0; 2 * DOF];
    s[..DOF].copy_from_slice(q);
    let mut drive = super::drive::DriveState::default();
    drive.lp.angle = lp_angle;
    drive.hp.angle = hp_angle;
    let off = crate::PerSupport::filled(rig.supports().len(), false);
    let (acc, _) = rig.accelerations(&s, &rig.phases(&drive), off);
    let mut r = [0.0; DOF];
    for i in 0..DOF {
        r[i] = acc[i] * rig.mass()[i];
    }
    r
}

/// The gravity-loaded static equilibrium q (rotors at rest at the given
/// angles): Newton's method on K_s·q + Dᵀ·Fb(D·q) = −weight, whose Jacobian
/// is the tangent stiffness. Converged when the residual is below 1e-11 of
/// the rotors' weight.
pub fn static_equilibrium(
    rig: &Rig,
    lp_angle: f64,
    hp_angle: f64,
) -> Result<[f64; DOF], EquilibriumError> {
    let parts = LinearParts::new(rig);
    let weight = rig.gravity * (rig.mass()[0] + rig.mass()[4]);
    let tolerance = 1e-11 * weight.max(1.0);
    let mut q = [0.0; DOF];
    let max_steps = 200;
    let mut norm = f64::INFINITY;
    for _ in 0..max_steps {
        let r = static_residual(rig, &q, lp_angle, hp_angle);
        norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= tolerance {
            return Ok(q);
        }
        let (dx, dy) = rig.bearing_offset(&q);
        let kb = rig.bearing.stiffness_matrix(dx, dy, lp_angle, hp_angle);
        let mut kt = &parts.stiffness + parts.bearing_stiffness(&kb);
        // Unloaded bearing: the HP rotor pivots freely on its one support;
        // a small spring on the bearing offset (a thousandth of the HP
        // rotor's first support) lets Newton reach contact.
        if kb[0][0] + kb[1][1] == 0.0 {
            let hp_support = rig.supports().iter().find(|s| s.point.rotor == Rotor::Hp);
            let soft = 1e-3 * hp_support.map_or(0.0, |s| s.stiffness);
            kt += parts.bearing_stiffness(&[[soft, 0.0], [0.0, soft]]);
        }
        let dq = kt
            .lu()
            .solve(&DVector::from_row_slice(&r))
            .ok_or(EquilibriumError::Singular)?;
        // Halve a step that does not lower the residual (contact changes
        // can overshoot); near the solution the full step always does.
        let mut scale = 1.0;
        loop {
            let mut trial = q;
            for i in 0..DOF {
                trial[i] += scale * dq[i];
            }
            let r_trial = static_residual(rig, &trial, lp_angle, hp_angle);
            let trial_norm = r_trial.iter().map(|v| v * v).sum::<f64>().sqrt();
            if trial_norm < norm || scale < 1e-4 {
                q = trial;
                break;
            }
            scale *= 0.5;
        }
    }
    Err(EquilibriumError::NoConvergence {
        iterations: max_steps,
        residual: norm,
    })
}
