//! The scenario file format: the shipped examples load and check, every
//! refusal names its line and its reason, and the stated limits (duration,
//! list lengths, file size and kind) are refused with their names.

use rotor_model::command::Command;
use rotor_scenario::{
    Planned, Scenario, ScenarioError, BUILTIN_SCENARIOS, MAX_DURATION_S, MAX_SCRIPT_ITEMS,
};
use std::path::Path;

#[test]
fn shipped_scenarios_load_and_check() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/scenarios");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut builtin: Vec<&str> = BUILTIN_SCENARIOS.iter().map(|(n, _)| *n).collect();
    builtin.sort();
    assert_eq!(names, builtin, "every shipped file is built in");
    for (name, text) in BUILTIN_SCENARIOS {
        let path = dir.join(format!("{name}.yaml"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
        let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let config = s
            .rig_config("defect", &[])
            .unwrap_or_else(|e| panic!("{e}"));
        let plan = s.check(&config).unwrap_or_else(|e| panic!("{e}"));
        assert!(!plan.is_empty(), "{name}");
        assert!(Scenario::load(name).is_ok());
    }
    assert!(matches!(
        Scenario::load("nonesuch"),
        Err(ScenarioError::Unknown { .. })
    ));
    assert!(matches!(
        Scenario::load("missing/scenario.yaml"),
        Err(ScenarioError::Read { .. })
    ));
    // The run-up crosses both main resonances of preset defect (550 … 900 rad/s).
    let runup = Scenario::load("runup").unwrap();
    let config = runup.rig_config("sfd", &[]).unwrap();
    assert!(!config.defect.present);
    let top = runup
        .check(&config)
        .unwrap()
        .iter()
        .filter_map(|c| match c.command {
            Planned::Command(Command::Speed {
                target_lp_speed, ..
            }) => Some(target_lp_speed),
            _ => None,
        })
        .fold(0.0, f64::max);
    assert!(top > 900.0);
}

/// The error of a scenario, parsed and checked against preset `defect`.
fn refusal(text: &str) -> ScenarioError {
    match Scenario::from_yaml_str(text, "bad.yaml") {
        Err(e) => e,
        Ok(s) => match s.rig_config("defect", &[]).and_then(|c| s.check(&c)) {
            Err(e) => e,
            Ok(_) => panic!("accepted:\n{text}"),
        },
    }
}

fn line(e: &ScenarioError) -> usize {
    match e {
        ScenarioError::Syntax { line, .. }
        | ScenarioError::Invalid { line, .. }
        | ScenarioError::Rig { line, .. } => *line,
        other => panic!("no line: {other}"),
    }
}

#[test]
fn every_refusal_names_the_line_and_the_reason() {
    let head = "duration: 10.0\nspeed:\n  - { hold: 600.0, for: 1.0 }\n";
    let cases: &[(&str, usize, &str)] = &[
        // YAML and schema errors, from the parser.
        ("duration: 10.0\nevents: [ { at: 1.0 }\n", 3, ""),
        (
            &format!("{head}events:\n  - at: 1.0\n    sfd: {{ hp_frnt: true }}\n"),
            6,
            "hp_frnt",
        ),
        (&format!("{head}  - {{ hold: 600.0, fro: 1.0 }}\n"), 4, "fro"),
        (&format!("{head}events:\n  - {{ at: soon, sfd: {{}} }}\n"), 5, "at"),
        // A damper at a position of the table that this rig does not have.
        (
            &format!("{head}events:\n  - {{ at: 1.0, sfd: {{ hp_rear: true }} }}\n"),
            5,
            "no damper `hp_rear`",
        ),
        ("speed: []\n", 1, "duration"),
        // Rules of the file itself.
        ("duration: -1.0\n", 1, "duration"),
        (
            &format!("{head}events:\n  - {{ at: 2.0, sfd: {{ lp_rear: true }} }}\n  - {{ at: 1.0, sfd: {{ lp_rear: false }} }}\n"),
            6,
            "time order",
        ),
        (
            &format!("{head}events:\n  - {{ at: -0.5, sfd: {{ lp_rear: true }} }}\n"),
            5,
            ">= 0",
        ),
        (
            &format!("{head}events:\n\n  - at: 10.0\n    sfd: {{ lp_rear: true }}\n"),
            6,
            "before the end",
        ),
        (
            &format!("{head}events:\n  - {{ at: 1.0, sfd: {{ lp_rear: true }}, defect: {{ present: false }} }}\n"),
            5,
            "exactly one",
        ),
        (&format!("{head}  - {{ ramp: 700.0 }}\n"), 4, "needs `rate`"),
        (&format!("{head}  - {{ ramp: 700.0, rate: 0.0 }}\n"), 4, "> 0"),
        (&format!("{head}  - {{ ramp: 700.0, hold: 1.0, rate: 1.0 }}\n"), 4, "exactly one"),
        (&format!("{head}  - {{ dwell: -2.0 }}\n"), 4, "dwell"),
        (&format!("{head}  - {{ hold: 600.0 }}\n"), 4, "needs `for`"),
        // Rules against the rig (preset defect: 1500 rad/s, 2000 rad/s²).
        (&format!("{head}  - {{ ramp: 1600.0, rate: 10.0 }}\n"), 4, "max_lp_speed"),
        (&format!("{head}  - {{ ramp: 700.0, rate: 5000.0 }}\n"), 4, "max_ramp_rate"),
        (&format!("{head}  - {{ ramp: 1000.0, rate: 10.0 }}\n"), 4, "after the end"),
        (
            &format!("set: {{ defect.present: false }}\n{head}events:\n  - {{ at: 1.0, defect_growth: {{ depth_rate: 1.0e-6, until_depth: 3.0e-5 }} }}\n"),
            6,
            "no defect",
        ),
        (
            &format!("{head}events:\n  - {{ at: 1.0, defect_growth: {{ depth_rate: 1.0e-6 }} }}\n"),
            5,
            "until_depth",
        ),
        (
            &format!("{head}events:\n  - {{ at: 1.0, defect: {{ present: true, length: 1.0 }} }}\n"),
            5,
            "circumference",
        ),
        ("set:\n  defect.presnt: false\nduration: 1.0\n", 2, "presnt"),
        ("rig: no-such-rig.yaml\nduration: 1.0\n", 1, "no-such-rig"),
    ];
    for (text, want_line, want) in cases {
        let e = refusal(text);
        let msg = e.to_string();
        eprintln!("{msg}");
        assert_eq!(line(&e), *want_line, "{msg}\n---\n{text}");
        assert!(msg.starts_with(&format!("bad.yaml:{want_line}:")), "{msg}");
        assert!(msg.contains(want), "`{want}` not in: {msg}");
    }
}

#[test]
fn the_stated_limits_are_refused_with_their_names() {
    let e = refusal("duration: 1.0e9\n").to_string();
    assert!(
        e.starts_with("bad.yaml:1:") && e.contains("MAX_DURATION_S"),
        "{e}"
    );
    // At the limit: accepted.
    Scenario::from_yaml_str(&format!("duration: {MAX_DURATION_S:?}\n"), "ok.yaml").unwrap();
    for list in ["speed", "events"] {
        let item = if list == "speed" {
            "{ dwell: 0.0 }"
        } else {
            "{ at: 0.0, sfd: { lp_rear: true } }"
        };
        let text = |n: usize| format!("duration: 10.0\n{list}: [{}]\n", vec![item; n].join(", "));
        Scenario::from_yaml_str(&text(MAX_SCRIPT_ITEMS), "ok.yaml").unwrap();
        let e = Scenario::from_yaml_str(&text(MAX_SCRIPT_ITEMS + 1), "bad.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("bad.yaml:2:")
                && e.contains(&format!("{} items", MAX_SCRIPT_ITEMS + 1))
                && e.contains("MAX_SCRIPT_ITEMS"),
            "{e}"
        );
    }
    // A device, a folder: refused before any read, the file named.
    for path in ["/dev/zero", "/"] {
        let e = Scenario::from_file(Path::new(path))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(path) && e.contains("not a regular file"),
            "{e}"
        );
    }
}

#[test]
fn a_degradation_plans_one_defect_command_a_snapshot_and_owns_the_defect() {
    let life = "{ life_h: 10.0, snapshots: 5, snapshot_s: 0.5, onset: 0.5, acceleration: 0.7, length: [0.3e-3, 2.0e-3], depth: [5.0e-6, 40.0e-6], scatter: 0.0 }";
    let config = rotor_model::config::RigConfig::preset("defect", &[]).unwrap();
    let s = Scenario::from_yaml_str(
        &format!("duration: 3.0\nevents:\n  - {{ at: 0.5, degradation: {life} }}\n"),
        "ok.yaml",
    )
    .unwrap();
    let plan = s.check(&config).unwrap();
    // Snapshots at 0, 2.5, 5, 7.5, 10 h of life from 0.5 s, 0.5 s apart:
    // healthy to half the life, then 0.3 mm growing to 2 mm at failure.
    let defects: Vec<(f64, bool, f64)> = plan
        .iter()
        .filter_map(|c| match c.command {
            Planned::Command(rotor_model::command::Command::Defect(p)) => {
                Some((c.time, p.present, p.length))
            }
            _ => None,
        })
        .collect();
    assert_eq!(defects.len(), 5);
    for (i, (t, present, _)) in defects.iter().enumerate() {
        assert!((t - (0.5 + 0.5 * i as f64)).abs() < 1e-12);
        assert_eq!(*present, i > 2, "snapshot {i}");
    }
    assert!((defects[4].2 - 2.0e-3).abs() < 1e-15);
    // Too long for the scenario, or an event inside it: refused by line.
    for (text, says) in [
        (format!("duration: 2.0\nevents:\n  - {{ at: 0.5, degradation: {life} }}\n"), "after the end of the scenario"),
        (
            format!("duration: 4.0\nevents:\n  - {{ at: 0.5, degradation: {life} }}\n  - {{ at: 1.0, defect: {{ present: false }} }}\n"),
            "falls inside the degradation",
        ),
    ] {
        let e = Scenario::from_yaml_str(&text, "bad.yaml")
            .unwrap()
            .check(&config)
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{e}");
    }
}

#[test]
fn a_degradation_roughens_the_surfaces_and_a_roughness_event_is_checked() {
    // Without scatter the roughness follows its mean in the logarithm:
    // 1 to onset (no command), then 9^0.2·(t − 0.5)/0.2 in the onset
    // phase: 9^0.1 at 60 % of the life (snapshot 3 of 0 … 5, 6 h of 10);
    // 9^(0.2 + 0.8·(1/3)²) at 80 %, 9 at failure.
    let life = "{ life_h: 10.0, snapshots: 6, snapshot_s: 0.5, onset: 0.5, acceleration: 0.7, length: [0.3e-3, 2.0e-3], depth: [5.0e-6, 40.0e-6], roughness: 9.0, scatter: 0.0 }";
    let config = rotor_model::config::RigConfig::preset("defect", &[]).unwrap();
    let plan = Scenario::from_yaml_str(
        &format!("duration: 3.5\nevents:\n  - {{ at: 0.5, degradation: {life} }}\n"),
        "ok.yaml",
    )
    .unwrap()
    .check(&config)
    .unwrap();
    let rough: Vec<(f64, f64)> = plan
        .iter()
        .filter_map(|c| match c.command {
            Planned::Command(Command::Roughness(r)) => Some((c.time, r)),
            _ => None,
        })
        .collect();
    let expected = [
        (2.0, 9f64.powf(0.1)),
        (2.5, 9f64.powf(0.2 + 0.8 / 9.0)),
        (3.0, 9.0),
    ];
    assert_eq!(rough.len(), 3, "{rough:?}");
    for ((t, r), (te, re)) in rough.iter().zip(expected) {
        assert!((t - te).abs() < 1e-12 && (r - re).abs() < 1e-9, "{t} {r}");
    }
    // A roughness event: set as given; out of (0, 100] refused by line.
    let ok = Scenario::from_yaml_str(
        "duration: 1.0\nevents:\n  - { at: 0.2, roughness: 3.0 }\n",
        "ok.yaml",
    )
    .unwrap()
    .check(&config)
    .unwrap();
    assert!(ok
        .iter()
        .any(|c| c.command == Planned::Command(Command::Roughness(3.0))));
    for bad in ["0.0", "-1.0", "101.0", ".nan"] {
        let e = Scenario::from_yaml_str(
            &format!("duration: 1.0\nevents:\n  - {{ at: 0.2, roughness: {bad} }}\n"),
            "bad.yaml",
        )
        .unwrap()
        .check(&config)
        .unwrap_err();
        assert_eq!(line(&e), 3, "{e}");
        assert!(e.to_string().contains("roughness"), "{e}");
    }
}
