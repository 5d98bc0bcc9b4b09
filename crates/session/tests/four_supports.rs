//! A rig with a fourth support position (`config/four_supports.yaml`: preset
//! sfd plus `hp_rear` and its damper): the model's support stiffness is the
//! hand-computed sum over the four supports (PHYSICS.md §2), and the
//! session's messages and commands carry four dampers.

use std::path::Path;

use rotor_measurement::SensorSet;
use rotor_model::command::{Command, CommandError};
use rotor_model::coord::{PHI_Y, X2};
use rotor_model::linear::LinearParts;
use rotor_model::Rig;
use rotor_session::interface::{Clock, RigState, SampleBlock, Topic};
use rotor_session::session::{Outputs, RigSession};
use rotor_session::RigSetup;

fn four() -> RigSetup {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/four_supports.yaml");
    RigSetup::load(path.to_str().unwrap(), &[]).expect("the four-support rig loads")
}

#[derive(Default)]
struct States(Vec<RigState>);

impl Outputs for States {
    fn block(&mut self, _: &'static Topic, _: &'static SensorSet, _: SampleBlock) {}
    fn state(&mut self, msg: RigState) {
        self.0.push(msg);
    }
    fn clock(&mut self, _: Clock) {}
}

#[test]
fn the_hp_rotor_stands_on_two_supports_as_the_sums_say() {
    let setup = four();
    let rig = Rig::new(&setup.rig);
    assert_eq!(rig.supports().len(), 4);
    let k = LinearParts::new(&rig).stiffness;
    // HP front at +l3 = 0.512 m, HP rear at -0.3 m, both 1.1e7 N/m:
    // Σk = 2.2e7, Σk·a = 1.1e7·(0.512 − 0.3), Σk·a² = 1.1e7·(0.512² + 0.3²).
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(k[(X2, X2)], 2.2e7), "{}", k[(X2, X2)]);
    assert!(close(k[(X2, PHI_Y)], 1.1e7 * 0.212), "{}", k[(X2, PHI_Y)]);
    assert!(
        close(k[(PHI_Y, PHI_Y)], 1.1e7 * (0.512 * 0.512 + 0.09)),
        "{}",
        k[(PHI_Y, PHI_Y)]
    );
}

#[test]
fn messages_and_commands_carry_four_dampers() {
    let setup = four();
    let mut session = RigSession::new(&setup, None, 0).unwrap();
    let mut out = States::default();
    session.tick(10, &mut out).unwrap();
    let first = &out.0[0];
    assert_eq!(
        first.support_names,
        ["lp_front", "lp_rear", "hp_front", "hp_rear"]
    );
    assert_eq!(first.sfd_enabled, [false; 4]);
    assert_eq!(first.sfd_max_eccentricity.len(), 4);
    // A command for three supports is refused; one for four is taken.
    assert_eq!(
        session.submit(Command::dampers(&[true; 3])),
        Err(CommandError::DamperCount {
            given: 3,
            supports: 4
        })
    );
    session
        .submit(Command::dampers(&[false, false, false, true]))
        .unwrap();
    let steps = session.steps_for(0.1);
    session.tick(steps, &mut out).unwrap();
    let last = out.0.last().unwrap();
    assert_eq!(last.sfd_enabled, [false, false, false, true]);
    assert!(last.sfd_max_eccentricity.iter().all(|e| e.is_finite()));
}

#[test]
fn a_damper_at_a_position_the_rig_lacks_is_refused_by_name() {
    let e = RigSetup::preset("sfd", &[("dampers.hp_rear.enabled".into(), "true".into())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("dampers"), "{e}");
}

#[derive(Default)]
struct Blocks(Vec<(&'static str, SampleBlock)>);

impl Outputs for Blocks {
    fn block(&mut self, topic: &'static Topic, _: &'static SensorSet, msg: SampleBlock) {
        self.0.push((topic.name, msg));
    }
    fn state(&mut self, _: RigState) {}
    fn clock(&mut self, _: Clock) {}
}

/// The fourth support's probes and accelerometers follow the others in
/// every support set, on its own noise streams: the three supports'
/// channels read as on the three-support rig's table.
#[test]
fn the_fourth_support_has_its_channels_in_every_support_set() {
    let setup = four();
    let mut session = RigSession::new(&setup, None, 0).unwrap();
    let mut out = Blocks::default();
    session.tick(2 * 512 * 2, &mut out).unwrap();
    let names = |topic: &str| -> Vec<String> {
        out.0
            .iter()
            .find(|(t, _)| *t == topic)
            .map(|(_, b)| b.channel_names.clone())
            .unwrap_or_default()
    };
    let accel = names("acceleration");
    assert_eq!(
        accel,
        [
            "lp_front_x",
            "lp_front_y",
            "lp_rear_x",
            "lp_rear_y",
            "hp_front_x",
            "hp_front_y",
            "hp_rear_x",
            "hp_rear_y"
        ]
    );
    let disp = names("displacement");
    assert_eq!(disp.len(), 12);
    assert_eq!(disp[10..], ["hp_rear_x", "hp_rear_y"]);
    assert_eq!(names("keyphasor"), ["lp_keyphasor", "hp_keyphasor"]);
    let streams: Vec<u64> = SensorSet::ACCELERATION
        .channels_of(&setup.rig)
        .iter()
        .map(|c| c.noise_stream)
        .collect();
    assert_eq!(streams, [10, 11, 12, 13, 14, 15, 18, 19]);
}
