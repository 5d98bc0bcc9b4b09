//! The one command type: every rule of its validation, refusals that
//! change nothing, and the plant's response to accepted commands.

use rotor_model::command::Command;
use rotor_model::config::RigConfig;
use rotor_model::coord;
use rotor_model::sim::Simulation;

fn preset(name: &str, over: &[(&str, &str)]) -> RigConfig {
    let over: Vec<(String, String)> = over
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    RigConfig::preset(name, &over).expect("preset")
}

#[test]
fn speed_commands_are_checked_against_the_drive_limits() {
    let cfg = preset("defect", &[]);
    let ok = Command::speed(800.0, 100.0, 0.0);
    ok.check(&cfg).unwrap();
    assert!(matches!(
        ok,
        Command::Speed {
            speed_ratio: None,
            ..
        }
    ));
    let ratio = Command::speed(800.0, 100.0, 1.4);
    ratio.check(&cfg).unwrap();
    assert!(matches!(ratio, Command::Speed { speed_ratio: Some(r), .. } if r == 1.4));
    let cases: [(f64, f64, f64, &str); 9] = [
        (f64::NAN, 100.0, 0.0, "target_lp_speed_rad_s = NaN"),
        (800.0, f64::INFINITY, 0.0, "ramp_rate_rad_s2 = inf"),
        (800.0, 100.0, f64::NAN, "speed_ratio = NaN"),
        (-1.0, 100.0, 0.0, "-1 rad/s is negative"),
        (
            1600.0,
            100.0,
            0.0,
            "1600 rad/s is above drive.max_lp_speed = 1500",
        ),
        (800.0, 0.0, 0.0, "ramp_rate_rad_s2 = 0"),
        (
            800.0,
            2500.0,
            0.0,
            "2500 rad/s^2 is above drive.max_ramp_rate = 2000",
        ),
        (800.0, 100.0, -1.3, "speed_ratio = -1.3"),
        (
            800.0,
            100.0,
            2.5,
            "speed_ratio = 2.5 is above drive.max_speed_ratio = 2",
        ),
    ];
    for (t, r, l, want) in cases {
        let e = Command::speed(t, r, l).check(&cfg).unwrap_err().to_string();
        assert!(e.contains(want), "({t}, {r}, {l}): {e}");
    }
}

#[test]
fn a_speed_command_ramps_with_continuous_angles() {
    let cfg = preset("defect", &[]);
    let mut sim = Simulation::new(&cfg);
    sim.advance_steps(100).unwrap();
    let before = sim.drive.at(sim.time());
    Command::speed(800.0, 1000.0, 0.0)
        .apply_to(&mut sim)
        .unwrap();
    let after = sim.drive.at(sim.time());
    assert_eq!(before.lp.angle, after.lp.angle);
    assert_eq!(before.lp.speed, after.lp.speed);
    sim.advance(0.2).unwrap();
    let d = sim.drive.at(sim.time());
    assert!((d.lp.speed - 800.0).abs() < 1e-9);
    assert!((d.hp.speed - 1.28 * 800.0).abs() < 1e-9);
}

#[test]
fn dampers_switch_between_steps_at_any_orbit() {
    let cfg = preset("sfd", &[]);
    let mut sim = Simulation::new(&cfg);
    Command::dampers(&[true, false, true])
        .apply_to(&mut sim)
        .unwrap();
    assert_eq!(*sim.dampers_on(), [true, false, true]);
    sim.advance(0.05).unwrap();
    // Put the LP journals beyond their clearance: switching LP rear on is
    // accepted, and its wall is seated at the journal (PHYSICS.md §8.2).
    let mut state = *sim.state();
    state[coord::Y1] = -0.5e-3;
    sim.set_state(state);
    Command::dampers(&[true; 3]).apply_to(&mut sim).unwrap();
    assert_eq!(*sim.dampers_on(), [true; 3]);
    let (x, y) = sim.rig().supports()[1].point.of(&sim.state()[..8]);
    assert_eq!(sim.walls()[1], x.hypot(y));
    assert!(sim.walls()[1] > cfg.dampers["lp_rear"].clearance);
    sim.advance(0.05).unwrap();
    // Switching off is accepted too.
    Command::dampers(&[false; 3]).apply_to(&mut sim).unwrap();
    assert_eq!(*sim.dampers_on(), [false; 3]);
}

#[test]
fn defect_changes_follow_the_configuration_rules() {
    let cfg = preset("sfd", &[]);
    let mut sim = Simulation::new(&cfg);
    assert!(sim.rig().bearing.defect.is_none());
    Command::defect(true, 10e-6, 5e-3, 0.5, &cfg.defect)
        .apply_to(&mut sim)
        .unwrap();
    let d = sim.rig().bearing.defect.expect("inserted");
    assert_eq!(d.depth, 10e-6);
    assert!((d.span - 5e-3 / 0.058).abs() < 1e-15);
    assert!(sim.rig().defect().present);
    let e = Command::defect(true, 10e-6, 1.0, 0.0, &cfg.defect)
        .check(&cfg)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("defect.length") && e.contains("circumference"),
        "{e}"
    );
    let e = Command::defect(true, -1e-6, 5e-3, 0.0, &cfg.defect)
        .check(&cfg)
        .unwrap_err()
        .to_string();
    assert!(e.contains("defect.depth"), "{e}");
    // The command is named once, as the source of the rule's message.
    assert!(e.starts_with("defect command: field `defect.depth`"), "{e}");
    assert_eq!(e.matches("defect command").count(), 1, "{e}");
    let current = sim.rig().defect();
    Command::defect(false, f64::NAN, f64::NAN, f64::NAN, &current)
        .apply_to(&mut sim)
        .unwrap();
    assert!(sim.rig().bearing.defect.is_none());
}

#[test]
fn a_present_defect_needs_depth_and_length_and_a_bounded_depth() {
    let cfg = preset("sfd", &[]);
    for (depth, length, field) in [
        (0.0, 5e-3, "defect.depth"),
        (10e-6, 0.0, "defect.length"),
        (1e308, 5e-3, "roller radius"),
    ] {
        let e = Command::defect(true, depth, length, 0.0, &cfg.defect)
            .check(&cfg)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{depth} {length}: {e}");
    }
}
