//! Physical rules a configuration must satisfy; each failure names the field
//! and the rule, so the user can fix the file without reading code.

use super::{BearingParams, ConfigError, DefectLocation, DefectParams, RigConfig};
use crate::frequencies::CharacteristicFrequencies;
use std::f64::consts::{PI, TAU};

/// Collects the checks for one source text.
struct Checker<'a> {
    source: &'a str,
}

impl Checker<'_> {
    fn err(&self, field: &str, value: impl ToString, rule: &str) -> ConfigError {
        ConfigError::Invalid {
            file: self.source.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            rule: rule.to_string(),
        }
    }

    fn positive(&self, field: &str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.err(field, v, "must be finite and > 0"))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.err(field, v, "must be finite and >= 0"))
        }
    }
}

/// The most further defects a rig carries (`defects:`): 16. Each is met
/// by every roller at every step; 10 000 of them ran the node at 0.015×
/// real time (issue 18), a handful costs little.
pub const MAX_EXTRA_DEFECTS: usize = 16;

/// A waviness of N waves is a profile the integrator must see: its line
/// N·f at the fastest the drive allows (`drive.max_lp_speed`, HP/LP ratio
/// up to `drive.max_speed_ratio`) must lie below half the solver's rate,
/// 1/(2·`solver.time_step`), or the steps alias it into a false line.
fn check_waviness_resolved(
    c: &Checker<'_>,
    field: &str,
    d: &DefectParams,
    rig: &RigConfig,
) -> Result<(), ConfigError> {
    if d.waviness == 0 {
        return Ok(());
    }
    let (drive, b) = (&rig.drive, &rig.bearing);
    let lp = drive.max_lp_speed;
    let nyquist_hz = 0.5 / rig.solver.time_step;
    // The rates are linear in the HP speed: the extremes are at the ends.
    let fastest_hz = [0.0, drive.speed_ratio, drive.max_speed_ratio]
        .iter()
        .map(|ratio| {
            let f = CharacteristicFrequencies::new(
                lp,
                ratio * lp,
                b.rollers,
                b.inner_radius,
                b.outer_radius,
            );
            // The rate at which one roller meets wave crests: what the
            // integrator must resolve, whether or not the rollers together
            // make a line a fixed sensor sees (PHYSICS.md §3).
            let n = f64::from(d.waviness);
            match d.location {
                DefectLocation::Inner => n * (f.lp_hz - f.cage_hz).abs(),
                DefectLocation::Outer => n * (f.hp_hz - f.cage_hz).abs(),
                DefectLocation::Roller => n * f.roller_spin_hz,
            }
        })
        .fold(0.0, f64::max);
    if fastest_hz < nyquist_hz {
        return Ok(());
    }
    Err(c.err(
        field,
        d.waviness,
        &format!(
            "meets wave crests at {fastest_hz:.4e} Hz at drive.max_lp_speed = {lp} rad/s: it must lie \
             below half the solver's rate, 1/(2*solver.time_step) = {nyquist_hz} Hz"
        ),
    ))
}

impl DefectParams {
    /// The defect's own rules on bearing `b`, named as `defect.…`.
    pub fn check(&self, b: &BearingParams, source: &str) -> Result<(), ConfigError> {
        self.check_as(b, source, "defect")
    }

    /// The defect's own rules on bearing `b`, its fields named under
    /// `prefix` (`defect`, `defects[1]`): finite, non-negative sizes, depth
    /// and length when present, a depth below the roller radius and a
    /// length below the surface that carries it (the ring's circumference;
    /// half the roller's, so that the spot's two contacts, half a turn of
    /// the roller apart, never overlap). A defect command is judged by
    /// these alone (it changes nothing else), at every step of a growth,
    /// so they cost no allocation when they pass.
    pub fn check_as(
        &self,
        b: &BearingParams,
        source: &str,
        prefix: &str,
    ) -> Result<(), ConfigError> {
        let c = Checker { source };
        let f = self;
        let field = |name: &str| format!("{prefix}.{name}");
        let fail = |name: &str, v: f64, rule: &str| Err(c.err(&field(name), v, rule));
        if !(f.depth.is_finite() && f.depth >= 0.0) {
            return fail("depth", f.depth, "must be finite and >= 0");
        }
        if !(f.length.is_finite() && f.length >= 0.0) {
            return fail("length", f.length, "must be finite and >= 0");
        }
        if !f.initial_angle.is_finite() {
            return fail("initial_angle", f.initial_angle, "must be finite");
        }
        // A present defect without depth or length would silently be no
        // defect at all.
        if f.present && f.depth <= 0.0 {
            return fail("depth", f.depth, "must be finite and > 0");
        }
        if f.present && f.waviness == 0 && f.length <= 0.0 {
            return fail("length", f.length, "must be finite and > 0");
        }
        let roller_radius = 0.5 * (b.outer_radius - b.inner_radius);
        if f.depth >= roller_radius {
            return fail(
                "depth",
                f.depth,
                &format!(
                    "must be smaller than the roller radius (bearing.outer_radius - bearing.inner_radius)/2 = {roller_radius} m"
                ),
            );
        }
        let (limit, surface) = match f.location {
            DefectLocation::Inner => (TAU * b.inner_radius, "the inner ring's circumference"),
            DefectLocation::Outer => (TAU * b.outer_radius, "the outer ring's circumference"),
            DefectLocation::Roller => (
                PI * roller_radius,
                "half a roller's circumference (pi*(bearing.outer_radius - bearing.inner_radius)/2)",
            ),
        };
        if f.waviness == 0 && f.length >= limit {
            return fail(
                "length",
                f.length,
                &format!("must be shorter than {surface} = {limit} m"),
            );
        }
        Ok(())
    }
}

impl RigConfig {
    /// The supports: each with a positive stiffness and a place on its
    /// shaft (its `axial` exactly when the geometry gives none), a damper
    /// at each and at no other position, and at least one on each rotor.
    fn check_positions(&self, c: &Checker<'_>) -> Result<(), ConfigError> {
        for (p, sp) in self.supports.iter() {
            let name = p.name;
            c.positive(&format!("supports.{name}.stiffness"), sp.stiffness)?;
            c.non_negative(&format!("supports.{name}.damping"), sp.damping)?;
            match (p.axial_from_geometry, sp.axial) {
                (Some(_), Some(a)) => {
                    return Err(c.err(
                        &format!("supports.{name}.axial"),
                        a,
                        "must be left out: the geometry places this position",
                    ))
                }
                (None, None) => {
                    return Err(c.err(
                        &format!("supports.{name}.axial"),
                        "(missing)",
                        "this position needs its signed axial place from its disc, m",
                    ))
                }
                (None, Some(a)) if !a.is_finite() => {
                    return Err(c.err(&format!("supports.{name}.axial"), a, "must be finite"))
                }
                _ => {}
            }
        }
        let names = |it: &mut dyn Iterator<Item = &'static str>| it.collect::<Vec<_>>().join(", ");
        let supports = names(&mut self.supports.positions().map(|p| p.name));
        let dampers = names(&mut self.dampers.at.positions().map(|p| p.name));
        if supports != dampers {
            return Err(c.err(
                "dampers",
                format!("[{dampers}]"),
                &format!("must name the positions of `supports` ([{supports}]), one damper each"),
            ));
        }
        for rotor in [crate::rig::Rotor::Lp, crate::rig::Rotor::Hp] {
            if !self.supports.positions().any(|p| p.rotor == rotor) {
                return Err(c.err(
                    "supports",
                    format!("[{supports}]"),
                    &format!("must hold the {rotor:?} rotor at one position at least"),
                ));
            }
        }
        Ok(())
    }

    /// Check every physical rule; the first broken one is returned.
    pub fn validate(&self, source: &str) -> Result<(), ConfigError> {
        let c = Checker { source };
        for (name, r) in [("lp", &self.rotors.lp), ("hp", &self.rotors.hp)] {
            c.positive(&format!("rotors.{name}.mass"), r.mass)?;
            c.positive(
                &format!("rotors.{name}.diametral_inertia"),
                r.diametral_inertia,
            )?;
            c.non_negative(&format!("rotors.{name}.polar_inertia"), r.polar_inertia)?;
        }
        let g = &self.geometry;
        for (name, v) in [
            ("l1", g.l1),
            ("l2", g.l2),
            ("l3", g.l3),
            ("l4", g.l4),
            ("l5", g.l5),
        ] {
            c.non_negative(&format!("geometry.{name}"), v)?;
        }
        self.check_positions(&c)?;
        c.non_negative("unbalance.lp_eccentricity", self.unbalance.lp_eccentricity)?;
        c.non_negative("unbalance.hp_eccentricity", self.unbalance.hp_eccentricity)?;

        let d = &self.drive;
        c.positive("drive.speed_ratio", d.speed_ratio)?;
        c.positive("drive.max_lp_speed", d.max_lp_speed)?;
        c.positive("drive.max_ramp_rate", d.max_ramp_rate)?;
        c.positive("drive.max_speed_ratio", d.max_speed_ratio)?;
        if d.speed_ratio > d.max_speed_ratio {
            return Err(c.err(
                "drive.speed_ratio",
                d.speed_ratio,
                "must not exceed drive.max_speed_ratio",
            ));
        }
        c.non_negative("drive.speed_fluctuation", d.speed_fluctuation)?;
        if d.speed_fluctuation >= 0.05 {
            return Err(c.err(
                "drive.speed_fluctuation",
                d.speed_fluctuation,
                "must be below 0.05 (a small relative RMS; 0.001 is typical)",
            ));
        }
        c.non_negative("drive.initial_lp_speed", d.initial_lp_speed)?;
        if d.initial_lp_speed > d.max_lp_speed {
            return Err(c.err(
                "drive.initial_lp_speed",
                d.initial_lp_speed,
                "must not exceed drive.max_lp_speed",
            ));
        }

        let b = &self.bearing;
        if b.rollers == 0 {
            return Err(c.err("bearing.rollers", b.rollers, "must be at least 1"));
        }
        c.positive("bearing.inner_radius", b.inner_radius)?;
        c.positive("bearing.outer_radius", b.outer_radius)?;
        if b.outer_radius <= b.inner_radius {
            return Err(c.err(
                "bearing.outer_radius",
                b.outer_radius,
                "must be larger than bearing.inner_radius",
            ));
        }
        // The HP rotor has one support: without the bearing it has no
        // static equilibrium.
        c.positive("bearing.contact_stiffness", b.contact_stiffness)?;
        if !(b.exponent.is_finite() && b.exponent >= 1.0) {
            return Err(c.err(
                "bearing.exponent",
                b.exponent,
                "must be finite and >= 1 (10/9 for line contact)",
            ));
        }
        c.non_negative("bearing.clearance", b.clearance)?;
        c.non_negative("bearing.slip", b.slip)?;
        if b.slip >= 0.5 {
            return Err(c.err(
                "bearing.slip",
                b.slip,
                "must be below 0.5 (a relative RMS deviation; 0.01-0.02 is typical)",
            ));
        }
        c.positive("bearing.slip_correlation_time", b.slip_correlation_time)?;
        c.non_negative("bearing.mean_slip", b.mean_slip)?;
        if b.mean_slip >= 0.2 {
            return Err(c.err(
                "bearing.mean_slip",
                b.mean_slip,
                "must be below 0.2 (a fraction of the rolling speed; 0.005-0.03 is typical)",
            ));
        }
        c.positive("bearing.mean_slip_load", b.mean_slip_load)?;

        self.defect.check(b, source)?;
        if self.defects.len() > MAX_EXTRA_DEFECTS {
            return Err(c.err(
                "defects",
                format!("a list of {}", self.defects.len()),
                &format!(
                    "holds at most {MAX_EXTRA_DEFECTS} defects (MAX_EXTRA_DEFECTS: each one is \
                     met by every roller at every step, and the node must keep real time)"
                ),
            ));
        }
        for (i, d) in self.defects.iter().enumerate() {
            d.check_as(b, source, &format!("defects[{i}]"))?;
        }

        for (p, sfd) in self.dampers.at.iter() {
            let name = p.name;
            c.positive(
                &format!("dampers.{name}.journal_radius"),
                sfd.journal_radius,
            )?;
            c.positive(&format!("dampers.{name}.land_length"), sfd.land_length)?;
            c.positive(&format!("dampers.{name}.clearance"), sfd.clearance)?;
            c.non_negative(&format!("dampers.{name}.viscosity"), sfd.viscosity)?;
        }
        let w = &self.dampers.wall;
        if !(w.eccentricity_limit > 0.0 && w.eccentricity_limit < 1.0) {
            return Err(c.err(
                "dampers.wall.eccentricity_limit",
                w.eccentricity_limit,
                "must lie strictly between 0 and 1",
            ));
        }
        c.positive("dampers.wall.contact_stiffness", w.contact_stiffness)?;
        c.non_negative("gravity", self.gravity)?;
        c.positive("solver.time_step", self.solver.time_step)?;
        if self.solver.time_step > 1e-3 {
            return Err(c.err(
                "solver.time_step",
                self.solver.time_step,
                "must be at most 1e-3 s (RK4 is unstable on these contacts far below that)",
            ));
        }
        for (i, d) in std::iter::once(&self.defect)
            .chain(&self.defects)
            .enumerate()
        {
            let field = if i == 0 {
                "defect.waviness".to_string()
            } else {
                format!("defects[{}].waviness", i - 1)
            };
            check_waviness_resolved(&c, &field, d, self)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::config::RigConfig;

    fn refused(key: &str, value: &str, expect_field: &str) {
        let over = [(key.to_string(), value.to_string())];
        let msg = RigConfig::preset("defect", &over).unwrap_err().to_string();
        assert!(
            msg.contains("preset defect") && msg.contains(expect_field),
            "{key}={value}: {msg}"
        );
    }

    #[test]
    fn each_rule_names_its_field() {
        refused("rotors.lp.mass", "0", "rotors.lp.mass");
        refused("rotors.hp.mass", "-3", "rotors.hp.mass");
        refused("bearing.rollers", "0", "bearing.rollers");
        refused("bearing.clearance", "-1e-6", "bearing.clearance");
        refused("bearing.clearance", ".nan", "bearing.clearance");
        refused("bearing.clearance", ".inf", "bearing.clearance");
        refused(
            "dampers.lp_rear.clearance",
            "0",
            "dampers.lp_rear.clearance",
        );
        refused("bearing.outer_radius", "0.05", "bearing.outer_radius");
        refused(
            "dampers.wall.eccentricity_limit",
            "1.0",
            "eccentricity_limit",
        );
        refused("drive.initial_lp_speed", "5000", "drive.initial_lp_speed");
        refused("solver.time_step", "0.01", "solver.time_step");
        refused("drive.speed_ratio", "2.5", "drive.speed_ratio");
    }

    #[test]
    fn waviness_above_the_solvers_nyquist_rate_is_refused() {
        // Preset defect: ri = 0.058 m, ro = 0.066 m, 1500 rad/s at most,
        // ratio up to 2, dt = 1/51200 s. Inner ring: with the HP at rest
        // (or at twice the LP), |fL − fc| = fL·ro/(ri + ro) = 238.73 Hz ·
        // 0.066/0.124 = 127.07 Hz a wave. Nyquist 25 600 Hz: 201 waves
        // (25 541 Hz) pass, 202 (25 668 Hz) do not.
        let ok = [("defect.waviness".to_string(), "201".to_string())];
        RigConfig::preset("defect", &ok).unwrap();
        refused("defect.waviness", "202", "25600 Hz");
        refused("defect.waviness", "1000000000", "defect.waviness");
    }

    #[test]
    fn more_than_sixteen_further_defects_are_refused() {
        let one =
            "{ present: true, depth: 1.0e-5, length: 1.0e-3, initial_angle: 0.0, location: outer }";
        let rig = |n: usize| {
            let text = RigConfig::preset_text("defect").unwrap();
            let list = vec![one; n].join(", ");
            RigConfig::from_yaml_str(&format!("{text}\ndefects: [{list}]\n"), "rig.yaml", &[])
        };
        assert_eq!(rig(16).unwrap().defects.len(), 16);
        let msg = rig(17).unwrap_err().to_string();
        assert!(
            msg.contains("rig.yaml") && msg.contains("`defects`") && msg.contains("at most 16"),
            "{msg}"
        );
    }

    #[test]
    fn wrong_type_names_its_field() {
        refused("bearing.rollers", "eight", "bearing.rollers");
        refused("defect.present", "3.5", "defect.present");
    }
}
