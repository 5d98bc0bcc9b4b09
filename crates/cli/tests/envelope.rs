//! `rotor-rig envelope` follows the configured fault: it reads and marks the
//! line of each present defect by its location (fi, fo or 2fs, from the
//! bearing's kinematics), sought where slip puts it.

use std::process::Command;

/// The envelope's printed lines: (label, kinematic Hz, dB over its floor).
fn envelope(sets: &[&str]) -> Vec<(String, f64, f64)> {
    let mut args = vec![
        "envelope",
        "--preset",
        "defect",
        "--speed",
        "700",
        "--duration",
        "2",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .args(&args)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|line| {
            // "fo (outer) = 116.73 Hz: envelope peak … over its floor"
            let (label, rest) = line.split_once(' ').unwrap();
            let hz: f64 = rest
                .split(" = ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            let db: f64 = rest
                .rsplit_once(" dB over its floor")
                .unwrap()
                .0
                .rsplit(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            (label.to_string(), hz, db)
        })
        .collect()
}

/// fi and fo at ω1 = 700, ω2 = 1.28·ω1 = 896 rad/s (the presets' speed ratio) for the presets' bearing (8
/// rollers, ri = 58 mm, ro = 66 mm), by docs/PHYSICS.md §3:
/// fi = Nb·ro·|fH − fL|/(ri + ro), fo = Nb·ri·|fH − fL|/(ri + ro).
fn kinematics() -> (f64, f64) {
    let (fl, fh) = (700.0 / std::f64::consts::TAU, 896.0 / std::f64::consts::TAU);
    let fi = 8.0 * 0.066 * (fh - fl) / 0.124;
    let fo = 8.0 * 0.058 * (fh - fl) / 0.124;
    (fi, fo)
}

#[test]
fn an_outer_ring_defect_is_read_at_fo_and_its_harmonics_not_at_fi() {
    let lines = envelope(&["defect.location=outer"]);
    let labels: Vec<&str> = lines.iter().map(|l| l.0.as_str()).collect();
    assert_eq!(labels, ["fo", "2fo", "3fo"]);
    let (_, fo) = kinematics();
    assert!(
        (lines[0].1 - fo).abs() < 0.01,
        "{lines:?} against fo = {fo}"
    );
    assert!(lines[0].2 > 20.0, "fo stands out of its floor: {lines:?}");
}

#[test]
fn a_healthy_rig_lists_where_each_fault_would_stand_and_fi_stays_low() {
    let lines = envelope(&["defect.present=false"]);
    let labels: Vec<&str> = lines.iter().map(|l| l.0.as_str()).collect();
    assert_eq!(
        labels,
        ["fi", "2fi", "3fi", "fo", "2fo", "3fo", "2fs", "4fs", "6fs"]
    );
    let (fi, _) = kinematics();
    assert!(
        (lines[0].1 - fi).abs() < 0.01,
        "{lines:?} against fi = {fi}"
    );
    // The inner-ring fault's line, for comparison, stands far out.
    let faulty = envelope(&[]);
    assert_eq!(faulty[0].0, "fi");
    assert!(
        faulty[0].2 > lines[0].2 + 20.0,
        "{faulty:?} against {lines:?}"
    );
}
