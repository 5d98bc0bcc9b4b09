//! The `rotor-rig` tool as a user runs it: fixed flags and outputs, and bad
//! input refused with a message, never a panic.

use std::process::Command;

fn rotor_rig(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .args(args)
        .output()
        .expect("runs")
}

#[test]
fn modes_json_gives_the_sfd_papers_two_frequencies() {
    let out = rotor_rig(&["modes", "--preset", "sfd", "--bearing", "stiff", "--json"]);
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f: Vec<f64> = doc["natural_frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "ascending: {f:?}");
    assert!((f[0] - 61.9).abs() < 0.01 * 61.9, "{f:?}");
    assert!((f[1] - 95.0).abs() < 0.01 * 95.0, "{f:?}");
}

#[test]
fn sweep_writes_the_documented_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let png = dir.path().join("s.png");
    let out = rotor_rig(&[
        "sweep",
        "--preset",
        "defect",
        "--from",
        "600",
        "--to",
        "610",
        "--step",
        "5",
        "--direction",
        "both",
        "--settle",
        "0.05",
        "--window",
        "0.05",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_succeeded(&out);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("direction,omega1_rad_s,amp_lp_m,amp_hp_m")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    let up: Vec<&str> = rows.iter().filter(|r| r[0] == "up").map(|r| r[1]).collect();
    let down: Vec<&str> = rows
        .iter()
        .filter(|r| r[0] == "down")
        .map(|r| r[1])
        .collect();
    assert_eq!(up, ["600", "605", "610"]);
    assert_eq!(down, ["610", "605", "600"]);
    for r in &rows {
        let a: f64 = r[2].parse().unwrap();
        assert!(a.is_finite() && a > 0.0);
    }
    // A PNG file, by its signature.
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
}

/// The run succeeded (else its stderr says why); its stderr.
fn assert_succeeded(out: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

fn assert_refused(out: &std::process::Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "should fail: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "missing `{n}` in: {err}");
    }
}

#[test]
fn bad_configuration_file_names_file_field_and_rule() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.yaml");
    let text = rotor_model::config::BUILTIN_DEFECT.replace("rollers: 8", "rollers: 0");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let out = rotor_rig(&["modes", "--preset", p]);
    assert_refused(&out, &["bad.yaml", "bearing.rollers", "at least 1"]);

    let text = rotor_model::config::BUILTIN_SFD.replace("clearance: 0.2e-3", "clearance: 0.0");
    std::fs::write(&path, text).unwrap();
    let out = rotor_rig(&["modes", "--preset", p]);
    assert_refused(&out, &["bad.yaml", "dampers.lp_front.clearance", "> 0"]);

    let text = rotor_model::config::BUILTIN_SFD.replace("gravity: 9.8", "gravity: 9.8\nmagic: 1");
    std::fs::write(&path, text).unwrap();
    let out = rotor_rig(&["modes", "--preset", p]);
    assert_refused(&out, &["bad.yaml", "magic"]);

    std::fs::write(&path, "rotors: [unclosed").unwrap();
    let out = rotor_rig(&["modes", "--preset", p]);
    assert_refused(&out, &["bad.yaml"]);

    let out = rotor_rig(&["modes", "--preset", "/no/such/file.yaml"]);
    assert_refused(&out, &["/no/such/file.yaml"]);
}

#[test]
fn bad_flags_are_refused_without_panic() {
    let out = rotor_rig(&["modes", "--set", "bearing.clearance=-1"]);
    assert_refused(&out, &["bearing.clearance"]);
    let out = rotor_rig(&["modes", "--set", "bearing.nope=1"]);
    assert_refused(&out, &["bearing.nope"]);
    let out = rotor_rig(&["modes", "--sfd", "middle"]);
    assert_refused(&out, &["middle"]);
    let out = rotor_rig(&["modes", "--speed", "NaN"]);
    assert_refused(&out, &["speed"]);
    let out = rotor_rig(&[
        "sweep",
        "--from",
        "900",
        "--to",
        "550",
        "--step",
        "1",
        "--out",
        "/tmp/x.csv",
    ]);
    assert_refused(&out, &["--to", "from = 900.0"]);
    // Plans that cannot be served are refused up front with the limit
    // named, not by an allocation abort.
    for (from, to, step, needle) in [
        ("550", "900", "1e-9", "more than the most 100000"),
        ("0", "1e300", "1e290", "more than the most 100000"),
        ("550", "1600", "100", "drive.max_lp_speed"),
    ] {
        let args = [
            "sweep",
            "--from",
            from,
            "--to",
            to,
            "--step",
            step,
            "--out",
            "/tmp/x.csv",
        ];
        assert_refused(&rotor_rig(&args), &[needle]);
    }
    let out = rotor_rig(&[
        "simulate",
        "--speed",
        "600",
        "--duration",
        "0.1",
        "--sample-rate",
        "30000",
        "--out",
        "/tmp/x.csv",
    ]);
    assert_refused(&out, &["--sample-rate"]);
}

/// The tool with its stdout on the write end of a pipe whose reader is
/// already gone (`rotor-rig ... | head` once head has exited).
fn rotor_rig_into_closed_pipe(args: &[&str]) -> std::process::Output {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .args(args)
        .stdout(writer)
        .output()
        .expect("runs")
}

/// The tool with its stdout on /dev/full (every write fails with ENOSPC).
fn rotor_rig_into_full_device(args: &[&str]) -> std::process::Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .args(args)
        .stdout(full)
        .output()
        .expect("runs")
}

#[test]
fn a_closed_stdout_ends_the_tool_quietly_as_sigpipe_would() {
    for args in [
        &["modes", "--preset", "sfd", "--bearing", "stiff"][..],
        &["modes", "--preset", "sfd", "--json"][..],
        &["--help"][..],
    ] {
        let out = rotor_rig_into_closed_pipe(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn a_full_stdout_is_an_error_with_a_message_not_a_panic() {
    for args in [
        &["modes", "--preset", "sfd", "--bearing", "stiff"][..],
        &["--help"][..],
        &["--version"][..],
    ] {
        let out = rotor_rig_into_full_device(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            matches!(out.status.code(), Some(c) if c != 0 && c != 101),
            "{args:?}: {:?} {stderr}",
            out.status
        );
        assert!(
            stderr.contains("cannot write to stdout") && stderr.contains("No space left"),
            "{args:?}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn simulate_refuses_a_run_longer_than_its_sample_limit_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sim.csv");
    let started = std::time::Instant::now();
    let out = rotor_rig(&[
        "simulate",
        "--speed",
        "700",
        "--duration",
        "1e9",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_refused(&out, &["--duration", "at most 2000000 samples", "78.1 s"]);
    assert!(!csv.exists(), "nothing written");
    // up front: no integration ran (generous: a debug-free release run takes ms)
    assert!(started.elapsed().as_secs() < 30);
}

#[test]
fn simulate_csv_header_has_units_and_outputs_go_into_new_folders() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("new").join("deeper").join("sim.csv");
    let out = rotor_rig(&[
        "simulate",
        "--preset",
        "sfd",
        "--speed",
        "250",
        "--settle",
        "0",
        "--duration",
        "0.01",
        "--out",
        csv.to_str().unwrap(),
    ]);
    let err = assert_succeeded(&out);
    assert!(
        err.contains("created folder") && err.contains(&format!("to {}", csv.display())),
        "{err}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "time_s,x1_m,y1_m,theta_x_rad,theta_y_rad,x2_m,y2_m,phi_x_rad,phi_y_rad,bearing_fx_n,bearing_fy_n"
    );
}

#[test]
fn record_force_replaces_a_bag_and_nothing_else() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("runs").join("bag_runup");
    let record = |extra: &[&str]| {
        let mut args = vec![
            "record",
            "--scenario",
            "runup",
            "--quiet",
            "--out",
            bag.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        rotor_rig(&args)
    };
    assert!(
        record(&[]).status.success(),
        "parents created like every other --out"
    );
    assert_refused(&record(&[]), &["already exists"]);
    // A file its manifest does not list is not the tool's: refused, kept.
    std::fs::write(bag.join("stale.mcap"), b"not from this run").unwrap();
    assert_refused(&record(&["--force"]), &["stale.mcap", "did not write"]);
    assert!(bag.join("stale.mcap").exists());
    std::fs::remove_file(bag.join("stale.mcap")).unwrap();
    let before = std::fs::read(bag.join("metadata.yaml")).unwrap();
    std::fs::write(bag.join("metadata.yaml"), b"changed by hand").unwrap();
    assert_refused(&record(&["--force"]), &["metadata.yaml", "changed since"]);
    std::fs::write(bag.join("metadata.yaml"), &before).unwrap();
    let out = record(&["--force"]);
    assert_succeeded(&out);
    assert!(bag.join("bag_runup_0.mcap").exists() && bag.join("metadata.yaml").exists());
    // a folder that holds anything but a bag is not removed
    let parent = dir.path().join("runs");
    let out = rotor_rig(&[
        "record",
        "--scenario",
        "runup",
        "--quiet",
        "--force",
        "--out",
        parent.to_str().unwrap(),
    ]);
    assert_refused(&out, &["--force replaces a bag folder only", "bag_runup"]);
    assert!(bag.join("metadata.yaml").exists());
}

#[test]
fn simulate_switches_the_dampers_at_the_given_time_and_not_before() {
    let dir = tempfile::tempdir().unwrap();
    // 0.1 s of preset sfd at 250 rad/s after 0.1 s settling, into `csv`.
    let simulate = |csv: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--preset",
            "sfd",
            "--speed",
            "250",
            "--settle",
            "0.1",
            "--duration",
            "0.1",
            "--out",
            csv.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        rotor_rig(&args)
    };
    let run = |name: &str, extra: &[&str]| {
        let csv = dir.path().join(name);
        let out = simulate(&csv, extra);
        let err = assert_succeeded(&out);
        (std::fs::read_to_string(csv).unwrap(), err)
    };
    let (plain, _) = run("plain.csv", &[]);
    let png = dir.path().join("switch.png");
    let (switched, err) = run(
        "switch.csv",
        &["--dampers-on-at", "0.15", "--plot", png.to_str().unwrap()],
    );
    assert!(err.contains("dampers on at t = 0.15"), "{err}");
    assert!(png.exists());
    let rows = |text: &str| -> Vec<(f64, String)> {
        text.lines()
            .skip(1)
            .map(|l| (l.split(',').next().unwrap().parse().unwrap(), l.to_string()))
            .collect()
    };
    let (a, b) = (rows(&plain), rows(&switched));
    assert_eq!(a.len(), b.len());
    // the same run up to the switch (deterministic), another one after it
    for ((t, ra), (_, rb)) in a.iter().zip(&b) {
        if *t <= 0.15 {
            assert_eq!(ra, rb, "before the switch at t = {t}");
        }
    }
    let differ = a
        .iter()
        .zip(&b)
        .filter(|((t, ra), (_, rb))| *t > 0.16 && ra != rb)
        .count();
    assert!(
        differ > 100,
        "the dampers changed the motion after the switch ({differ} rows)"
    );
    // outside the run: refused with the range
    let out = simulate(&dir.path().join("x.csv"), &["--dampers-on-at", "5"]);
    assert_refused(&out, &["--dampers-on-at 5", "within the run"]);
}

#[test]
fn a_four_support_rig_runs_with_its_fourth_damper_on() {
    // config/four_supports.yaml: preset sfd plus support and damper hp_rear.
    let rig = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../config/four_supports.yaml"
    );
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let csv = dir.path().join(name);
        let mut args = vec![
            "simulate",
            "--preset",
            rig,
            "--speed",
            "250",
            "--settle",
            "0",
            "--duration",
            "0.05",
            "--out",
        ];
        args.push(csv.to_str().unwrap());
        args.extend_from_slice(extra);
        let out = rotor_rig(&args);
        assert_succeeded(&out);
        std::fs::read_to_string(csv).unwrap()
    };
    let off = run("off.csv", &[]);
    let on = run("on.csv", &["--sfd", "hp-rear"]);
    assert_eq!(off.lines().count(), on.lines().count());
    assert_ne!(off, on, "the damper at hp_rear acts on the motion");
    // The presets have no fourth support: refused with the rig's names.
    let csv = dir.path().join("x.csv");
    let out = rotor_rig(&[
        "simulate",
        "--preset",
        "sfd",
        "--sfd",
        "hp-rear",
        "--speed",
        "250",
        "--duration",
        "0.01",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_refused(&out, &["hp-rear", "lp-front, lp-rear, hp-front"]);
}
