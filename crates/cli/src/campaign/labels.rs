//! `labels.yaml`, the label file beside each job's bag.

use std::fmt::Write as _;

use rotor_model::frequencies::CharacteristicFrequencies;
use rotor_scenario::GroundTruth;
use rotor_session::RigSetup;

use super::plan::{plant_values, Job};

/// `labels.yaml` of a job: its matrix values as the plant ran them, its
/// fault's ground truth at the held speeds (the bag's `state` topic
/// carries it per message), the mean slip and the lines where it puts them
/// as the truth at the job's end has them (they depend on the load the run
/// found), and a run to failure's `life` lines.
pub(super) fn labels_yaml(
    job: &Job,
    setup: &RigSetup,
    duration: f64,
    end: &GroundTruth,
    life: Option<String>,
) -> String {
    let rig = &setup.rig;
    let lp = rig.drive.initial_lp_speed;
    let f = CharacteristicFrequencies::new(
        lp,
        rig.drive.speed_ratio * lp,
        rig.bearing.rollers,
        rig.bearing.inner_radius,
        rig.bearing.outer_radius,
    );
    let mut out = format!("job: {}\nduration_s: {duration:?}\nmatrix:\n", job.index);
    for (k, v) in plant_values(job, setup) {
        let _ = writeln!(out, "  {k}: {v}");
    }
    let d = &rig.defect;
    let _ = write!(
        out,
        "truth:\n  lp_speed_rad_s: {lp:?}\n  hp_speed_rad_s: {:?}\n  bearing_slip: {:?}\n  faults:\n",
        rig.drive.speed_ratio * lp,
        rig.bearing.slip
    );
    let faults: Vec<_> = std::iter::once(d)
        .chain(&rig.defects)
        .filter(|d| d.present)
        .collect();
    if faults.is_empty() {
        out.push_str("    []\n");
    }
    for d in faults {
        let _ = writeln!(
            out,
            "    - {{ location: {}, depth_m: {:?}, length_m: {:?}, initial_angle_rad: {:?}, onset_s: 0.0, line_hz: {:?} }}",
            d.location.name(),
            d.depth,
            d.length,
            d.initial_angle,
            f.defect_lines(d.location, d.waviness).first_or_zero()
        );
    }
    let _ = writeln!(
        out,
        "  lines_hz: {{ lp: {:?}, hp: {:?}, cage: {:?}, inner: {:?}, outer: {:?}, roller_spin: {:?}, roller: {:?} }}",
        f.lp_hz, f.hp_hz, f.cage_hz, f.inner_defect_hz, f.outer_defect_hz, f.roller_spin_hz, f.roller_defect_hz
    );
    let s = &end.slipping_frequencies;
    let _ = writeln!(
        out,
        "  at_end: {{ time_s: {:?}, lp_speed_rad_s: {:?}, mean_slip: {:?}, slipping_lines_hz: {{ cage: {:?}, inner: {:?}, outer: {:?}, roller: {:?} }} }}",
        end.time, end.lp_speed, end.mean_slip, s.cage_hz, s.inner_defect_hz, s.outer_defect_hz, s.roller_defect_hz
    );
    out.push_str(&life.unwrap_or_default());
    out
}
