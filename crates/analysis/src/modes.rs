//! Linearised modes at a given speed: eigenvalues of the state matrix of
//! M·q̈ + (C + ω1·G1 + ω2·G2)·q̇ + K·q = 0, with whirl direction and damping
//! ratio, and the critical speeds where the 1×LP and 1×HP lines cross them.
//!
//! The inter-shaft bearing is either stiff (a rigid joint: the rings move
//! together, imposed by projecting onto the constraint's null space) or
//! linearised at the gravity-loaded static equilibrium, its stiffness
//! averaged over one roller pitch of cage angle. Dampers are left out (their
//! film is nonlinear with no unique linearisation).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rotor_model::linear::{static_equilibrium, EquilibriumError, LinearParts};
use rotor_model::{Rig, DOF};
use serde::Serialize;

/// How the inter-shaft bearing enters the linear model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BearingTreatment {
    /// A rigid joint between the rings.
    Stiff,
    /// Its tangent stiffness at the gravity-loaded static equilibrium.
    Static,
}

/// Direction of a mode's whirl relative to the spin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    /// With the spin.
    Forward,
    /// Against the spin.
    Backward,
    /// Not rotating, x and y modes coinciding (a degenerate pair, listed
    /// once: any line through the centre is an orbit).
    Planar,
    /// Not rotating, an x mode alone at its frequency (the orbit is a
    /// horizontal line): at rest with an anisotropic bearing.
    Horizontal,
    /// Not rotating, a y mode alone at its frequency (a vertical line).
    Vertical,
}

/// One mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// Damped natural frequency Im(λ)/2π, Hz.
    pub frequency_hz: f64,
    /// Damping ratio −Re(λ)/|λ|.
    pub damping_ratio: f64,
    /// Whirl direction.
    pub whirl: Whirl,
}

/// Why modes could not be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModesError {
    /// The static equilibrium for the linearised bearing was not found.
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    /// The (reduced) mass matrix is singular.
    #[error("singular mass matrix")]
    SingularMass,
    /// A speed is not finite or negative.
    #[error("speed {speed} rad/s must be finite and >= 0")]
    BadSpeed {
        /// The speed.
        speed: f64,
    },
}

/// The linear model reduced to the coordinates that remain free.
struct Reduced {
    /// q = T·r.
    t: DMatrix<f64>,
    m: DMatrix<f64>,
    k: DMatrix<f64>,
    c: DMatrix<f64>,
    g_lp: DMatrix<f64>,
    g_hp: DMatrix<f64>,
}

/// Average bearing stiffness over one roller pitch at the static equilibrium.
fn averaged_bearing_stiffness(rig: &Rig) -> Result<[[f64; 2]; 2], EquilibriumError> {
    let samples = 16;
    let pitch = std::f64::consts::TAU / rig.bearing.rollers() as f64;
    let mut k = [[0.0; 2]; 2];
    for i in 0..samples {
        // The cage angle equals the LP angle when the HP rotor is turned as far.
        let angle = pitch * i as f64 / samples as f64;
        let q = static_equilibrium(rig, angle, angle)?;
        let (dx, dy) = rig.bearing_offset(&q);
        let ki = rig.bearing.stiffness_matrix(dx, dy, angle, angle);
        for a in 0..2 {
            for b in 0..2 {
                k[a][b] += ki[a][b] / samples as f64;
            }
        }
    }
    Ok(k)
}

fn reduce(rig: &Rig, treatment: BearingTreatment) -> Result<Reduced, ModesError> {
    let p = LinearParts::new(rig);
    let (t, k) = match treatment {
        BearingTreatment::Static => {
            let kb = averaged_bearing_stiffness(rig)?;
            (
                DMatrix::identity(DOF, DOF),
                &p.stiffness + p.bearing_stiffness(&kb),
            )
        }
        BearingTreatment::Stiff => {
            // Null space of D (the ring offset): eigenvectors of DᵀD with
            // eigenvalue zero.
            let dtd = p.bearing_rows.transpose() * &p.bearing_rows;
            let eig = dtd.symmetric_eigen();
            let scale = eig.eigenvalues.amax().max(1.0);
            let cols: Vec<DVector<f64>> = (0..DOF)
                .filter(|&i| eig.eigenvalues[i].abs() < 1e-12 * scale)
                .map(|i| eig.eigenvectors.column(i).into_owned())
                .collect();
            (DMatrix::from_columns(&cols), p.stiffness.clone())
        }
    };
    let tt = t.transpose();
    Ok(Reduced {
        m: &tt * &p.mass * &t,
        k: &tt * k * &t,
        c: &tt * &p.damping * &t,
        g_lp: &tt * &p.gyro_lp * &t,
        g_hp: &tt * &p.gyro_hp * &t,
        t,
    })
}

/// Modes at LP speed `lp_speed` (rad/s), HP at λ times it, sorted by
/// frequency. At rest a degenerate x/y pair is listed once, as planar; an x
/// or y mode alone at its frequency (the gravity-loaded bearing is stiffer
/// vertically) as horizontal or vertical.
pub fn modes(
    rig: &Rig,
    treatment: BearingTreatment,
    lp_speed: f64,
) -> Result<Vec<Mode>, ModesError> {
    let reduced = reduce(rig, treatment)?;
    modes_of(&reduced, lp_speed, rig.config.drive.speed_ratio)
}

fn modes_of(r: &Reduced, lp_speed: f64, ratio: f64) -> Result<Vec<Mode>, ModesError> {
    if !(lp_speed.is_finite() && lp_speed >= 0.0) {
        return Err(ModesError::BadSpeed { speed: lp_speed });
    }
    let n = r.m.nrows();
    let m_inv = r.m.clone().try_inverse().ok_or(ModesError::SingularMass)?;
    let cg = &r.c + &r.g_lp * lp_speed + &r.g_hp * (ratio * lp_speed);
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-&m_inv * &r.k));
    a.view_mut((n, n), (n, n)).copy_from(&(-&m_inv * cg));
    let eigenvalues = a.complex_eigenvalues();

    let oscillating: Vec<Complex64> = eigenvalues.iter().copied().filter(|l| l.im > 0.0).collect();
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-7 * a.abs();
    let mut found: Vec<Mode> = Vec::new();
    for (i, lambda) in oscillating.iter().enumerate() {
        let frequency_hz = lambda.im / std::f64::consts::TAU;
        let damping_ratio = -lambda.re / lambda.norm();
        let whirl = if lp_speed == 0.0 {
            let degenerate = oscillating
                .iter()
                .enumerate()
                .any(|(j, other)| j != i && same(lambda.im, other.im));
            if degenerate {
                Whirl::Planar
            } else {
                plane_of(&disc_motion(&a, *lambda, &r.t))
            }
        } else {
            whirl_of(&disc_motion(&a, *lambda, &r.t))
        };
        // A degenerate pair is one planar mode: list it once.
        let duplicate =
            whirl == Whirl::Planar && found.iter().any(|m| same(m.frequency_hz, frequency_hz));
        if !duplicate {
            found.push(Mode {
                frequency_hz,
                damping_ratio,
                whirl,
            });
        }
    }
    found.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(found)
}

/// The disc centres' motion in the mode of eigenvalue λ (Im λ > 0): the
/// eigenvector, by inverse iteration, back in the full coordinates, so that
/// each disc centre moves as x = Re(X·e^{λt}), y = Re(Y·e^{λt}).
fn disc_motion(a: &DMatrix<f64>, lambda: Complex64, t: &DMatrix<f64>) -> DVector<Complex64> {
    let n = a.nrows();
    let ac = a.map(|v| Complex64::new(v, 0.0));
    // Shift slightly off the eigenvalue so the solve is well posed.
    let shift = lambda * Complex64::new(1.0 + 1e-10, 1e-10);
    let shifted = ac - DMatrix::<Complex64>::identity(n, n) * shift;
    let lu = shifted.lu();
    let mut v = DVector::from_element(n, Complex64::new(1.0, 0.3));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(w) => {
                let norm = w.norm();
                v = w / Complex64::new(norm, 0.0);
            }
            None => break,
        }
    }
    // q = T·r (the first half of the state).
    let r = v.rows(0, n / 2).into_owned();
    t.map(|v| Complex64::new(v, 0.0)) * r
}

/// The disc centres' (x, y) coordinate pairs in `q`.
const DISC_XY: [(usize, usize); 2] = [(0, 1), (4, 5)];

/// Whirl direction: the orbit turns with the spin (+z) when Im(X·conj(Y))
/// summed over the two discs is > 0.
fn whirl_of(q: &DVector<Complex64>) -> Whirl {
    let sense: f64 = DISC_XY
        .iter()
        .map(|&(ix, iy)| (q[ix] * q[iy].conj()).im)
        .sum();
    if sense > 0.0 {
        Whirl::Forward
    } else {
        Whirl::Backward
    }
}

/// The plane of a mode that does not rotate: where the disc centres move
/// more, along x or along y.
fn plane_of(q: &DVector<Complex64>) -> Whirl {
    let (x, y) = DISC_XY.iter().fold((0.0, 0.0), |(x, y), &(ix, iy)| {
        (x + q[ix].norm_sqr(), y + q[iy].norm_sqr())
    });
    if x >= y {
        Whirl::Horizontal
    } else {
        Whirl::Vertical
    }
}

/// One speed's modes, for a Campbell diagram.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampbellPoint {
    /// LP speed, rad/s.
    pub lp_speed: f64,
    /// Modes at that speed, by frequency.
    pub modes: Vec<Mode>,
}

/// Modes over a range of LP speeds.
pub fn campbell(
    rig: &Rig,
    treatment: BearingTreatment,
    speeds: &[f64],
) -> Result<Vec<CampbellPoint>, ModesError> {
    let reduced = reduce(rig, treatment)?;
    speeds
        .iter()
        .map(|&w| {
            Ok(CampbellPoint {
                lp_speed: w,
                modes: modes_of(&reduced, w, rig.config.drive.speed_ratio)?,
            })
        })
        .collect()
}

/// A critical speed: where an excitation line meets a mode's frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalSpeed {
    /// "lp" (1×LP line) or "hp" (1×HP line).
    pub excitation: &'static str,
    /// Index of the mode (by frequency order at each speed).
    pub mode_index: usize,
    /// Its whirl there.
    pub whirl: Whirl,
    /// LP speed at the crossing, rad/s.
    pub lp_speed: f64,
    /// The mode's frequency there, Hz.
    pub frequency_hz: f64,
}

/// Critical speeds from a Campbell table: sign changes of f_mode − f_line,
/// placed by linear interpolation between the table's speeds.
pub fn critical_speeds(table: &[CampbellPoint], ratio: f64) -> Vec<CriticalSpeed> {
    let mut out = Vec::new();
    for (excitation, factor) in [("lp", 1.0), ("hp", ratio)] {
        for pair in table.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let count = a.modes.len().min(b.modes.len());
            for i in 0..count {
                let line = |w: f64| factor * w / std::f64::consts::TAU;
                let ga = a.modes[i].frequency_hz - line(a.lp_speed);
                let gb = b.modes[i].frequency_hz - line(b.lp_speed);
                if ga == 0.0 || ga * gb < 0.0 {
                    let s = ga / (ga - gb);
                    let w = a.lp_speed + s * (b.lp_speed - a.lp_speed);
                    out.push(CriticalSpeed {
                        excitation,
                        mode_index: i,
                        whirl: a.modes[i].whirl,
                        lp_speed: w,
                        frequency_hz: line(w),
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| a.lp_speed.total_cmp(&b.lp_speed));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rotor_model::config::RigConfig;

    #[test]
    fn sfd_preset_stiff_bearing_at_rest_matches_paper() {
        // The SFD paper: first two natural frequencies 61.9 Hz and 95 Hz.
        let rig = Rig::new(&RigConfig::preset("sfd", &[]).unwrap());
        let m = modes(&rig, BearingTreatment::Stiff, 0.0).unwrap();
        assert!((m[0].frequency_hz - 61.9).abs() < 0.01 * 61.9, "{m:?}");
        assert!((m[1].frequency_hz - 95.0).abs() < 0.01 * 95.0, "{m:?}");
    }

    #[test]
    fn spinning_splits_modes_into_forward_and_backward() {
        let rig = Rig::new(&RigConfig::preset("sfd", &[]).unwrap());
        let m = modes(&rig, BearingTreatment::Stiff, 600.0).unwrap();
        assert!(m.iter().any(|x| x.whirl == Whirl::Forward));
        assert!(m.iter().any(|x| x.whirl == Whirl::Backward));
        // Gyroscopic stiffening: the highest (tilting) forward mode rises
        // with speed, its backward twin falls.
        let top_fw = m.iter().rfind(|x| x.whirl == Whirl::Forward).unwrap();
        let top_bw = m.iter().rfind(|x| x.whirl == Whirl::Backward).unwrap();
        assert!(top_fw.frequency_hz > top_bw.frequency_hz);
    }

    #[test]
    fn at_rest_a_degenerate_pair_is_planar_and_a_lone_mode_names_its_plane() {
        // The stiff joint is isotropic: every mode at rest is an x/y pair,
        // listed once (the stiff rig has 8 in-plane degrees of freedom less
        // the joint's 2, so 3 distinct frequencies).
        let rig = Rig::new(&RigConfig::preset("sfd", &[]).unwrap());
        let stiff = modes(&rig, BearingTreatment::Stiff, 0.0).unwrap();
        assert!(stiff.iter().all(|m| m.whirl == Whirl::Planar), "{stiff:?}");
        // The gravity-loaded bearing is stiffer vertically: no pair is
        // degenerate, and each mode moves the discs along one axis; the
        // bearing-dominated mode is higher in y than in x.
        let rig = Rig::new(&RigConfig::preset("defect", &[]).unwrap());
        let loaded = modes(&rig, BearingTreatment::Static, 0.0).unwrap();
        assert!(
            loaded
                .iter()
                .all(|m| matches!(m.whirl, Whirl::Horizontal | Whirl::Vertical)),
            "{loaded:?}"
        );
        let x = loaded
            .iter()
            .filter(|m| m.whirl == Whirl::Horizontal)
            .count();
        let y = loaded.iter().filter(|m| m.whirl == Whirl::Vertical).count();
        assert_eq!(x, y, "one x and one y mode per planar pair: {loaded:?}");
        let top_x = loaded
            .iter()
            .rfind(|m| m.whirl == Whirl::Horizontal)
            .unwrap();
        let top_y = loaded.iter().rfind(|m| m.whirl == Whirl::Vertical).unwrap();
        assert!(top_y.frequency_hz > top_x.frequency_hz, "{loaded:?}");
    }
}
