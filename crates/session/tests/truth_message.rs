//! The truth message carries the mean slip and where the slipping cage
//! puts the defect's lines (PHYSICS.md §3, "Slip": fi' = (1 − s̄)·fi), and
//! nothing of a defect on a healthy rig.

use rotor_measurement::SensorSet;
use rotor_session::diagnosis::RigTruth;
use rotor_session::interface::{Clock, RigState, SampleBlock, Topic};
use rotor_session::session::{Outputs, RigSession};
use rotor_session::RigSetup;

#[derive(Default)]
struct Truths(Vec<RigTruth>);

impl Outputs for Truths {
    fn block(&mut self, _: &'static Topic, _: &'static SensorSet, _: SampleBlock) {}
    fn state(&mut self, _: RigState) {}
    fn clock(&mut self, _: Clock) {}
    fn truth(&mut self, msg: RigTruth) {
        self.0.push(msg);
    }
}

/// The last truth message after 0.2 s of preset `defect` with `overrides`.
fn last_truth(overrides: &[(&str, &str)]) -> RigTruth {
    let over: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let setup = RigSetup::preset("defect", &over).unwrap();
    let mut session = RigSession::new(&setup, None, 0).unwrap();
    let mut out = Truths::default();
    let steps = session.steps_for(0.2);
    session.tick(steps, &mut out).unwrap();
    out.0.pop().expect("a truth message")
}

#[test]
fn the_truth_says_where_the_slipping_cage_puts_the_line() {
    // `lab` sets the mean slip s̄0 = 3 % at F0: s̄ = s̄0·F0/(F0 + F̄) < 3 %.
    let t = last_truth(&[("realism", "lab")]);
    assert!(t.mean_slip > 0.0 && t.mean_slip < 0.03, "{}", t.mean_slip);
    let fi = t.inner_defect_freq_hz;
    assert_eq!(t.defects.len(), 1);
    assert_eq!(t.defects[0].line_hz, fi, "the kinematic line");
    assert_eq!(t.slipping_defect_lines_hz.len(), 1);
    let want = (1.0 - t.mean_slip) * fi;
    assert!(
        (t.slipping_defect_lines_hz[0] - want).abs() < 1e-9 * fi,
        "{} Hz, (1 − s̄)·fi = {want} Hz",
        t.slipping_defect_lines_hz[0]
    );
    // Paper realism: no mean slip, the line where the kinematics put it.
    let t = last_truth(&[]);
    assert_eq!(t.mean_slip, 0.0);
    assert_eq!(t.slipping_defect_lines_hz, [t.inner_defect_freq_hz]);
    // Healthy: no defect, no line.
    let t = last_truth(&[("defect.present", "false")]);
    assert!(t.defects.is_empty() && t.slipping_defect_lines_hz.is_empty());
}
