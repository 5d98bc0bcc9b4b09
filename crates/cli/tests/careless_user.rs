//! `record` and `campaign` on a bad day, as a careless user has it: a
//! foreign file in the output folder, kill -9 and rerun, Ctrl-C and read
//! back, a full disk, a typo'd matrix, `/dev/zero` as a rig. Every run is
//! bounded in memory (`prlimit --as`) and in time (killed after a
//! generous deadline, a hang guard and no speed claim).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Address space of every run: 4 GiB (a release run of the rig needs
/// about 100 MB; an unbounded read of `/dev/zero` would pass it).
const MEMORY_LIMIT: &str = "--as=4294967296";
/// Wall time after which a run counts as hung.
const HANG_S: u64 = 300;

fn rotor_rig(args: &[&str]) -> Command {
    let mut c = Command::new("prlimit");
    c.arg(MEMORY_LIMIT)
        .arg("--")
        .arg(env!("CARGO_BIN_EXE_rotor-rig"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Wait for `child`, killing it (and failing) after [`HANG_S`].
fn finish(mut child: Child) -> Output {
    let deadline = Instant::now() + Duration::from_secs(HANG_S);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("hung for {HANG_S} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = finish(rotor_rig(args).spawn().unwrap());
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The first partial folder `.NAME.partial-…` in `parent` whose MCAP holds
/// more than `bytes`, waited for while `child` runs.
fn wait_for_partial(parent: &Path, name: &str, bytes: u64, child: &mut Child) -> PathBuf {
    let deadline = Instant::now() + Duration::from_secs(HANG_S);
    loop {
        assert!(child.try_wait().unwrap().is_none(), "ended too early");
        assert!(Instant::now() < deadline, "no partial folder of {name}");
        let prefix = format!(".{name}.partial-");
        let Ok(entries) = std::fs::read_dir(parent) else {
            std::thread::sleep(Duration::from_millis(5));
            continue;
        };
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            let mcap = e.path().join(format!("{name}_0.mcap"));
            if n.starts_with(&prefix) && std::fs::metadata(&mcap).is_ok_and(|m| m.len() > bytes) {
                return e.path();
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(child.id().to_string())
        .status()
        .unwrap()
        .success();
    assert!(ok);
}

/// Messages of an MCAP file a stream reader recovers (up to the first
/// record cut short).
fn recovered_messages(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .take_while(Result::is_ok)
        .count()
}

const CAMPAIGN: &str = "preset: defect\nduration: 1.0\nmatrix:\n  speed: [600.0, 700.0]\n  defect.present: [true, false]\n";

fn campaign_file(dir: &Path, text: &str) -> PathBuf {
    let file = dir.join("campaign.yaml");
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn foreign_files_in_the_output_folder_survive_and_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = campaign_file(dir.path(), CAMPAIGN);
    let out = dir.path().join("v");
    std::fs::create_dir_all(out.join("job_0000")).unwrap();
    std::fs::write(out.join("job_0000/metadata.yaml"), "mine").unwrap();
    std::fs::write(out.join("job_0000/important.dat"), "mine").unwrap();
    let (ok, _, err) = run(&["campaign", s(&file), "--out", s(&out)]);
    assert!(!ok);
    assert!(
        err.contains("job_0000") && err.contains("did not write"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(out.join("job_0000/important.dat")).unwrap(),
        b"mine"
    );
    assert_eq!(
        std::fs::read(out.join("job_0000/metadata.yaml")).unwrap(),
        b"mine"
    );
    // The other jobs are written and complete.
    for j in 1..4 {
        assert!(out
            .join(format!("job_000{j}/rotor-rig-manifest.json"))
            .exists());
    }
    // Nor is another tool's index replaced.
    let other = dir.path().join("w");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("index.csv"), "a,b\n").unwrap();
    let (ok, _, err) = run(&["campaign", s(&file), "--out", s(&other)]);
    assert!(!ok && err.contains("index.csv"), "{err}");
    assert_eq!(std::fs::read(other.join("index.csv")).unwrap(), b"a,b\n");
    // Nor another campaign's folder.
    let file2 = dir.path().join("other.yaml");
    std::fs::write(&file2, CAMPAIGN.replace("700.0", "710.0")).unwrap();
    let index = std::fs::read(out.join("index.csv")).unwrap();
    let (ok, _, err) = run(&["campaign", s(&file2), "--out", s(&out)]);
    assert!(!ok && err.contains("not this one"), "{err}");
    assert_eq!(std::fs::read(out.join("index.csv")).unwrap(), index);
    // `record --force` removes nothing but a bag either.
    let (ok, _, err) = run(&[
        "record",
        "--scenario",
        "runup",
        "--out",
        s(&out.join("job_0000")),
        "--force",
    ]);
    assert!(!ok && err.contains("important.dat"), "{err}");
    assert!(out.join("job_0000/important.dat").exists());
}

#[test]
fn a_campaign_killed_mid_job_reruns_to_completion_with_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    // 8 s jobs: long enough to be caught mid-write.
    let text = CAMPAIGN.replace("duration: 1.0", "duration: 8.0");
    let file = campaign_file(dir.path(), &text);
    let out = dir.path().join("v");
    let mut child = rotor_rig(&["campaign", s(&file), "--out", s(&out)])
        .spawn()
        .unwrap();
    let partial = wait_for_partial(&out, "job_0001", 1 << 20, &mut child);
    signal(&child, "KILL");
    finish(child);
    assert!(out.join("job_0000/rotor-rig-manifest.json").exists());
    assert!(
        !out.join("job_0001").exists(),
        "no half-written job in place"
    );
    // What kill -9 leaves is what a stream reader recovers.
    let mcap = partial.join("job_0001_0.mcap");
    assert!(recovered_messages(&mcap) > 0);
    let bytes = std::fs::read(&mcap).unwrap();
    assert!(
        !matches!(mcap::Summary::read(&bytes), Ok(Some(_))),
        "no summary"
    );

    let (ok, stdout, err) = run(&["campaign", s(&file), "--out", s(&out)]);
    assert!(ok, "{err}");
    assert!(
        err.contains("interrupted run") && err.contains("no summary"),
        "{err}"
    );
    assert!(
        stdout.contains("3 job(s) written, 1 complete already"),
        "{stdout}"
    );
    assert!(!partial.exists());
    // Job 1, rerun, is byte for byte the job run alone.
    let alone = dir.path().join("alone");
    let (ok, _, err) = run(&["campaign", s(&file), "--out", s(&alone), "--index", "1"]);
    assert!(ok, "{err}");
    for name in ["job_0001_0.mcap", "metadata.yaml", "labels.yaml"] {
        let a = std::fs::read(out.join("job_0001").join(name)).unwrap();
        let b = std::fs::read(alone.join("job_0001").join(name)).unwrap();
        assert!(a == b, "{name}");
    }
    // A second rerun does nothing; --redo redoes every job.
    let (ok, stdout, _) = run(&["campaign", s(&file), "--out", s(&out)]);
    assert!(
        ok && stdout.contains("0 job(s) written, 4 complete already"),
        "{stdout}"
    );
    let (ok, stdout, err) = run(&[
        "campaign",
        s(&file),
        "--out",
        s(&out),
        "--redo",
        "--index",
        "2",
    ]);
    assert!(ok && stdout.contains("1 job(s) written"), "{stdout}{err}");
}

#[test]
fn sigint_during_record_leaves_a_closed_bag_whose_summary_and_metadata_agree() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    let mut child = rotor_rig(&["record", "--scenario", "runup", "--out", s(&bag)])
        .spawn()
        .unwrap();
    wait_for_partial(dir.path(), "bag", 4 << 20, &mut child);
    signal(&child, "INT");
    let out = finish(child);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("interrupted by a signal"), "{err}");
    let bytes = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.expect("statistics");
    let streamed = mcap::MessageStream::new(&bytes).unwrap().count() as u64;
    assert_eq!(stats.message_count, streamed);
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    let info = &meta["rosbag2_bagfile_information"];
    assert_eq!(info["message_count"].as_u64(), Some(streamed));
    let at: f64 = info["custom_data"]["rotor_rig.interrupted_at_s"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(at > 0.0 && at < 19.0, "{at}");
    // The clock ran to where the signal stopped it, and no further.
    let last_clock_ns = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/clock")
        .map(|m| m.log_time)
        .max()
        .unwrap();
    assert!(
        (last_clock_ns as f64 * 1e-9 - at).abs() < 0.011,
        "{last_clock_ns} vs {at}"
    );
}

#[test]
fn a_record_killed_mid_run_is_cleaned_by_the_next_run_which_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    let mut child = rotor_rig(&["record", "--scenario", "runup", "--out", s(&bag)])
        .spawn()
        .unwrap();
    let partial = wait_for_partial(dir.path(), "bag", 2 << 20, &mut child);
    signal(&child, "KILL");
    finish(child);
    assert!(!bag.exists());
    assert!(recovered_messages(&partial.join("bag_0.mcap")) > 0);
    let (ok, _, err) = run(&["record", "--scenario", "runup", "--out", s(&bag), "--quiet"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("interrupted run") && err.contains("no summary"),
        "{err}"
    );
    assert!(!partial.exists());
    let bytes = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
}

#[test]
fn a_full_disk_says_no_space_left_and_leaves_no_partial_job() {
    let dir = tempfile::tempdir().unwrap();
    let file = campaign_file(dir.path(), CAMPAIGN);
    let mnt = dir.path().join("small");
    std::fs::create_dir_all(&mnt).unwrap();
    // 2 MB: less than one 1 s job (3.3 MB). Needs root, as the tests run.
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=2m", "tmpfs", s(&mnt)])
        .status()
        .unwrap()
        .success();
    assert!(mounted, "mount -t tmpfs needs root");
    let out = mnt.join("v");
    let result = run(&["campaign", s(&file), "--out", s(&out)]);
    let left: Vec<String> = std::fs::read_dir(&out)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    Command::new("umount").arg(&mnt).status().unwrap();
    let (ok, stdout, err) = result;
    assert!(!ok);
    assert!(
        err.contains("no space left on the device (ENOSPC)"),
        "{err}"
    );
    assert!(err.contains("the campaign stops"), "{err}");
    assert!(stdout.contains("0 job(s) written"), "{stdout}");
    let mut left = left;
    left.sort();
    assert_eq!(left, ["index.csv", "rotor-rig-campaign.json"]);
}

#[test]
fn typos_and_bombs_are_refused_before_any_bag_with_the_limit_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let refused = |name: &str, text: &str, expect: &str| {
        let file = d.join(format!("{name}.yaml"));
        std::fs::write(&file, text).unwrap();
        let out = d.join(name);
        let (ok, _, err) = run(&["campaign", s(&file), "--out", s(&out)]);
        assert!(!ok, "{name}");
        assert!(err.contains(expect), "{name}: {err}");
        assert!(!out.exists(), "{name}: nothing written");
    };
    refused(
        "conflict",
        "duration: 1.0\nmatrix:\n  speed: [600.0]\n  drive.initial_lp_speed: [700.0]\n",
        "`speed` and `drive.initial_lp_speed`",
    );
    refused(
        "nested",
        "duration: 1.0\nmatrix:\n  defect.present: [true]\n  defect: [1]\n",
        "`defect.present` and `defect`",
    );
    let list = vec!["1"; 65_536].join(",");
    refused(
        "overflow",
        &format!("duration: 1.0\nmatrix:\n  a.b: [{list}]\n  a.c: [{list}]\n  a.d: [{list}]\n  a.e: [{list}]\n"),
        "65536 x 65536 x 65536 x 65536 jobs, over the limit of 100000 (MAX_JOBS)",
    );
    refused(
        "duration",
        "duration: 1.0e9\nmatrix:\n  speed: [600.0]\n",
        "over the limit of 3600 s (MAX_DURATION_S)",
    );
    refused(
        "waviness",
        "duration: 1.0\nmatrix:\n  defect.waviness: [1000000000]\n",
        "below half the solver's rate",
    );
    refused(
        "devzero",
        "rig: /dev/zero\nduration: 1.0\nmatrix:\n  speed: [600.0]\n",
        "not a regular file",
    );
    let one =
        "{ present: true, depth: 1.0e-5, length: 1.0e-3, initial_angle: 0.0, location: outer }";
    let rig = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../config/defect.yaml"
    ))
    .unwrap();
    std::fs::write(
        d.join("many.yaml"),
        format!("{rig}\ndefects: [{}]\n", vec![one; 10_000].join(", ")),
    )
    .unwrap();
    refused(
        "defects",
        "rig: many.yaml\nduration: 1.0\nmatrix:\n  speed: [600.0]\n",
        "holds at most 16 defects (MAX_EXTRA_DEFECTS",
    );
    // A scenario, a --preset and a campaign file alike.
    let (ok, _, err) = run(&[
        "record",
        "--scenario",
        "/dev/urandom",
        "--out",
        s(&d.join("r")),
    ]);
    assert!(!ok && err.contains("not a regular file"), "{err}");
    let sim = d.join("sim");
    let (ok, _, err) = run(&[
        "simulate",
        "--preset",
        "/dev/zero",
        "--speed",
        "600",
        "--duration",
        "0.1",
        "--out",
        s(&sim),
    ]);
    assert!(!ok && err.contains("not a regular file"), "{err}");
    let (ok, _, err) = run(&["campaign", "/dev/zero", "--out", s(&d.join("c"))]);
    assert!(!ok && err.contains("not a regular file"), "{err}");
    // Names as the node checks them.
    let ok_file = campaign_file(d, CAMPAIGN);
    for cmd in [
        vec![
            "record",
            "--scenario",
            "runup",
            "--out",
            s(&d.join("ns")),
            "--ns",
            "bad name",
        ],
        vec![
            "campaign",
            s(&ok_file),
            "--out",
            s(&d.join("ns")),
            "--ns",
            "bad name",
        ],
    ] {
        let (ok, _, err) = run(&cmd);
        assert!(
            !ok && err.contains("invalid namespace `/bad name`"),
            "{err}"
        );
    }
}

#[test]
fn list_prints_every_job_as_it_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    // Job 2 of 3 is refused: the rows before it are printed first.
    let file = campaign_file(
        dir.path(),
        "duration: 1.0\nmatrix:\n  speed: [600.0, 700.0, 5000.0]\n",
    );
    let (ok, stdout, err) = run(&["campaign", s(&file), "--out", "unused", "--list"]);
    assert!(!ok);
    assert_eq!(
        stdout,
        "job,bag,speed\n0,job_0000,600.0\n1,job_0001,700.0\n"
    );
    assert!(
        err.contains("job 2") && err.contains("drive.initial_lp_speed"),
        "{err}"
    );
}
