//! The ground truth of a run: what the model is doing at an instant, to
//! label the sensor data with.

use crate::LifeTruth;
use rotor_model::bearing::DefectProfile;
use rotor_model::config::DefectLocation;
use rotor_model::frequencies::{CharacteristicFrequencies, DefectLines};
use rotor_model::sim::Simulation;
use rotor_model::PerSupport;
use std::f64::consts::TAU;

/// The rig's true condition at one instant.
///
/// Taken right after a step ([`GroundTruth::of`]), it describes the model
/// that produced that step's observation: events due at this instant are
/// applied only before the next step, so a sample and its truth always
/// agree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundTruth {
    /// Simulated time, s.
    pub time: f64,
    /// Whether the bearing carries its (first) defect.
    pub defect_present: bool,
    /// Where it sits (inner without a defect).
    pub defect_location: DefectLocation,
    /// Defect depth δe, m (0 without a defect).
    pub defect_depth: f64,
    /// Defect arc length le, m (0 without a defect).
    pub defect_length: f64,
    /// Defect angular span Δ = le/r on its surface of radius r, rad (0
    /// without a defect).
    pub defect_span: f64,
    /// Leading-edge angle wrapped to [0, 2π), rad (0 without a defect):
    /// θe = φ1 + φe on the inner ring, φ2 + φe on the outer ring; for a
    /// roller defect the spot's angle χ on roller 1 from the outward
    /// radial direction.
    pub defect_angle: f64,
    /// The first defect's characteristic line at the present speeds,
    /// rolling without slip (fi, fo or 2·fs; for waviness the first of
    /// [`Self::defect_lines`]), Hz (0 without a defect or a line).
    pub defect_line_hz: f64,
    /// Every line the first defect makes, rolling without slip (one for a
    /// local defect; for waviness those its order lets through, possibly
    /// none: PHYSICS.md §3).
    pub defect_lines: DefectLines,
    /// The same lines where they sit, with the cage's mean slip
    /// ([`Self::mean_slip`]).
    pub slipping_defect_lines: DefectLines,
    /// Defects present: the first and the rig file's further ones.
    pub defect_count: u32,
    /// When the first defect appeared, s (0 without a defect).
    pub defect_onset: f64,
    /// Cage angle θc wrapped to [0, 2π), with slip, rad.
    pub cage_angle: f64,
    /// Slip: the relative deviation of the cage's speed over the inner
    /// ring from rolling without slip, now (random part minus mean slip).
    pub cage_slip: f64,
    /// Roller 1's spin angle χ0, with slip, wrapped to [0, 2π), rad: a
    /// roller defect's leading edge is at χ0 + φe.
    pub roller_spin_angle: f64,
    /// The mean slip at the bearing's present load: the fraction by which
    /// the cage rolls slower over the inner ring (PHYSICS.md §3, "Slip").
    pub mean_slip: f64,
    /// LP rotor speed, rad/s.
    pub lp_speed: f64,
    /// HP rotor speed, rad/s.
    pub hp_speed: f64,
    /// LP rotor angle φ1 wrapped to [0, 2π), rad.
    pub lp_angle: f64,
    /// HP rotor angle φ2 wrapped to [0, 2π), rad.
    pub hp_angle: f64,
    /// Squeeze film dampers on, in support order.
    pub dampers_on: PerSupport<bool>,
    /// Each damper's journal: its largest eccentricity ratio e/cl since the
    /// plant's record of peaks was last restarted (the previous state
    /// instant, in a session), on or off; above 1 is beyond the clearance.
    pub journal_peak_eccentricity: PerSupport<f64>,
    /// Steps that ended with each damper's journal against its wall, since
    /// the plant started.
    pub wall_contacts: PerSupport<u64>,
    /// Characteristic frequencies at the present speeds, rolling without
    /// slip (the kinematic values), Hz.
    pub frequencies: CharacteristicFrequencies,
    /// The same with the mean slip: where the lines sit, Hz.
    pub slipping_frequencies: CharacteristicFrequencies,
    /// Run to failure: where the snapshot being played stands in the
    /// life of the scenario's degradation (`None` without one;
    /// [`GroundTruth::with_life`]).
    pub life: Option<LifeTruth>,
}

impl GroundTruth {
    /// The truth of the simulation as it stands.
    pub fn of(sim: &Simulation) -> Self {
        let t = sim.time();
        let k = sim.drive.at(t);
        let b = &sim.rig().bearing;
        let params = &sim.rig().config.bearing;
        let defect = b.defect;
        // The kinematic lines (no slip) and those the cage's mean slip moves.
        let lines_at_slip = |slip| {
            let (rollers, ri, ro) = (b.rollers() as u32, b.inner_radius, b.outer_radius);
            CharacteristicFrequencies::slipping(k.lp.speed, k.hp.speed, rollers, ri, ro, slip)
        };
        let frequencies = lines_at_slip(0.0);
        let mean_slip = sim.mean_slip();
        let slipping_frequencies = lines_at_slip(mean_slip);
        let lines_of = |f: &CharacteristicFrequencies| {
            defect.map_or(DefectLines::default(), |d| {
                f.defect_lines(d.location, d.waves)
            })
        };
        let defect_lines = lines_of(&frequencies);
        let (lag, slip) = sim.cage_slip();
        let cage_angle = b.cage_angle(k.lp.angle, k.hp.angle) + lag;
        let phase = b.slipped_cage_phase_with(
            rotor_model::fastmath::Phasor::of_angle(cage_angle),
            k.lp.angle,
            k.hp.angle,
            lag,
        );
        let defect_angle = |d: &DefectProfile| match d.location {
            DefectLocation::Inner => (k.lp.angle + d.initial_angle).rem_euclid(TAU),
            DefectLocation::Outer => (k.hp.angle + d.initial_angle).rem_euclid(TAU),
            DefectLocation::Roller => (phase.roller_spin + d.initial_angle).rem_euclid(TAU),
        };
        Self {
            time: t,
            defect_present: defect.is_some(),
            defect_location: defect.map_or(DefectLocation::Inner, |d| d.location),
            defect_depth: defect.map_or(0.0, |d| d.depth),
            defect_length: defect.map_or(0.0, |d| d.length(params)),
            defect_span: defect.map_or(0.0, |d| d.span),
            defect_angle: defect.as_ref().map_or(0.0, defect_angle),
            defect_line_hz: defect_lines.first_or_zero(),
            defect_lines,
            slipping_defect_lines: lines_of(&slipping_frequencies),
            defect_count: b.defects().count() as u32,
            defect_onset: sim.defect_onset().unwrap_or(0.0),
            cage_angle: cage_angle.rem_euclid(TAU),
            cage_slip: slip,
            roller_spin_angle: phase.roller_spin.rem_euclid(TAU),
            mean_slip,
            lp_speed: k.lp.speed,
            hp_speed: k.hp.speed,
            lp_angle: k.lp.angle.rem_euclid(TAU),
            hp_angle: k.hp.angle.rem_euclid(TAU),
            dampers_on: sim.dampers_on(),
            journal_peak_eccentricity: sim.journal_peaks(),
            wall_contacts: sim.wall_contacts_by_damper(),
            frequencies,
            slipping_frequencies,
            life: None,
        }
    }

    /// The same truth with the life a scenario's degradation stands at
    /// ([`crate::ScenarioRunner::life`]).
    pub fn with_life(self, life: Option<LifeTruth>) -> Self {
        Self { life, ..self }
    }
}
