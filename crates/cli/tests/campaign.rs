//! `rotor-rig campaign`: the 2 × 2 campaign of issue 9 (speed 600/700 rad/s
//! × defect present/absent, 1 s each): four bags and an index whose labels
//! match each bag's own ground truth (its `truth` messages, read back with
//! the mcap crate), and a job run alone by `--index` gives the same bytes.

use std::path::Path;
use std::process::Command;

use rotor_session::diagnosis::RigTruth;
use rotor_session::interface::RigState;

const CAMPAIGN: &str = r"preset: defect
duration: 1.0
matrix:
  speed: [600.0, 700.0]
  defect.present: [true, false]
";

fn rotor_rig(args: &[&str], file: &Path, out: &Path) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .arg("campaign")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap()
}

/// Every message of `topic` in a bag.
fn messages<T: serde::de::DeserializeOwned>(mcap_path: &Path, topic: &str) -> Vec<T> {
    let bytes = std::fs::read(mcap_path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| {
            assert_eq!(&m.data[..4], &[0, 1, 0, 0]);
            cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&m.data[4..])
                .unwrap()
                .0
        })
        .collect()
}

#[test]
fn a_two_by_two_campaign_is_labelled_and_reproducible_by_index() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("campaign.yaml");
    std::fs::write(&file, CAMPAIGN).unwrap();
    let full = dir.path().join("full");
    let listed = rotor_rig(&["--list"], &file, &full);
    rotor_rig(&["--jobs", "2"], &file, &full);
    let index = std::fs::read_to_string(full.join("index.csv")).unwrap();
    assert_eq!(index, listed, "--list prints the index");
    let rows: Vec<Vec<&str>> = index.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0], ["job", "bag", "speed", "defect.present"]);
    assert_eq!(rows.len(), 5, "{index}");
    // The product in the order written, the last key fastest.
    let expected = [
        ("600.0", "true"),
        ("600.0", "false"),
        ("700.0", "true"),
        ("700.0", "false"),
    ];
    for (job, (row, (speed, present))) in rows[1..].iter().zip(expected).enumerate() {
        assert_eq!(row[0], job.to_string());
        assert_eq!((row[2], row[3]), (speed, present), "job {job}");
        let bag = full.join(row[1]);
        let mcap_path = bag.join(format!("{}_0.mcap", row[1]));
        let states: Vec<RigState> = messages(&mcap_path, "/rig/state");
        let truths: Vec<RigTruth> = messages(&mcap_path, "/rig/truth");
        // 1 s at 20 Hz, both ends.
        assert_eq!(states.len(), 21, "job {job}");
        assert_eq!(truths.len(), 21, "job {job}");
        let speed: f64 = speed.parse().unwrap();
        let present: bool = present.parse().unwrap();
        for (s, t) in states.iter().zip(&truths) {
            assert!((s.lp_speed_rad_s - speed).abs() < 1e-9, "job {job}: {s:?}");
            assert_eq!(t.defects.len(), usize::from(present), "job {job}");
            // fi = Nb·ro·|fH − fL|/(ri + ro) at the held speeds.
            let fi = 8.0 * 0.066 * (0.28 * speed / std::f64::consts::TAU) / 0.124;
            assert!((t.inner_defect_freq_hz - fi).abs() < 1e-9 * fi);
            if let Some(d) = t.defects.first() {
                assert_eq!(d.line_hz, t.inner_defect_freq_hz);
            }
        }
        let labels = std::fs::read_to_string(bag.join("labels.yaml")).unwrap();
        let labels: serde_yaml::Value = serde_yaml::from_str(&labels).unwrap();
        assert_eq!(
            labels["truth"]["faults"].as_sequence().unwrap().len(),
            usize::from(present)
        );
        assert_eq!(labels["truth"]["lp_speed_rad_s"].as_f64(), Some(speed));
    }
    // Job 2 alone, in another folder: the same bytes, bag and metadata.
    let alone = dir.path().join("alone");
    rotor_rig(&["--index", "2"], &file, &alone);
    for name in ["job_0002_0.mcap", "metadata.yaml", "labels.yaml"] {
        let a = std::fs::read(full.join("job_0002").join(name)).unwrap();
        let b = std::fs::read(alone.join("job_0002").join(name)).unwrap();
        assert!(a == b, "{name} differs between the full run and --index 2");
    }
    assert!(!alone.join("job_0001").exists());
    // Rerun into the full run's folder (a requeued array task): job 2 is
    // complete already and kept, the others are left alone.
    let before = std::fs::read(full.join("job_0002/job_0002_0.mcap")).unwrap();
    rotor_rig(&["--index", "2"], &file, &full);
    assert!(std::fs::read(full.join("job_0002/job_0002_0.mcap")).unwrap() == before);
    assert!(full.join("job_0003/job_0003_0.mcap").exists());
    assert_eq!(
        std::fs::read_to_string(alone.join("index.csv")).unwrap(),
        index
    );
}

/// `fault: [outer, none]`: one list holds a faulty and the healthy rig; the
/// index and the labels say what each job's set-up holds.
#[test]
fn a_fault_list_names_the_healthy_rig_beside_the_faulty() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("campaign.yaml");
    std::fs::write(
        &file,
        "preset: defect\nduration: 0.1\nmatrix:\n  speed: [700.0]\n  fault: [outer, none]\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    rotor_rig(&[], &file, &out);
    let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
    assert_eq!(
        index,
        "job,bag,speed,fault\n0,job_0000,700.0,outer\n1,job_0001,700.0,none\n"
    );
    let labels = |job: &str| -> serde_yaml::Value {
        let text = std::fs::read_to_string(out.join(job).join("labels.yaml")).unwrap();
        serde_yaml::from_str(&text).unwrap()
    };
    let faulty = labels("job_0000");
    let faults = faulty["truth"]["faults"].as_sequence().unwrap();
    assert_eq!(faults.len(), 1);
    assert_eq!(faults[0]["location"].as_str(), Some("outer"));
    assert_eq!(faulty["matrix"]["fault"].as_str(), Some("outer"));
    let healthy = labels("job_0001");
    assert!(healthy["truth"]["faults"].as_sequence().unwrap().is_empty());
    assert_eq!(healthy["matrix"]["fault"].as_str(), Some("none"));
    // `fault` sets defect.present and defect.location: either beside it is refused.
    for other in ["defect.present: [true]", "defect.location: [inner]"] {
        std::fs::write(
            &file,
            format!("preset: defect\nduration: 0.1\nmatrix:\n  fault: [none]\n  {other}\n"),
        )
        .unwrap();
        let output = Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
            .args(["campaign", "--list", "--out"])
            .arg(dir.path().join("refused"))
            .arg(&file)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{other}: accepted");
        assert!(err.contains("set the same value"), "{other}: {err}");
    }
}

#[test]
fn a_run_to_failure_campaign_is_a_job_per_snapshot_labelled_with_its_life() {
    // 5 snapshots over 10 h, onset at 50 %: jobs 0–2 healthy (life 0, 2.5
    // and 5 h: onset is the first snapshot after 5 h), 3 and 4 faulty, the
    // last at failure (remaining useful life 0) with the failure size and
    // roughness.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("life.yaml");
    std::fs::write(
        &file,
        "preset: defect\nduration: 0.05\ndegradation: { life_h: 10.0, snapshots: 5, onset: 0.5, acceleration: 0.7, length: [0.3e-3, 2.0e-3], depth: [5.0e-6, 40.0e-6], roughness: 4.0, seed: 3 }\nmatrix: { realism: [lab] }\n",
    )
    .unwrap();
    let out = dir.path().join("ds");
    let listed = rotor_rig(&["--list"], &file, &out);
    assert_eq!(listed.lines().next(), Some("job,bag,snapshot,realism"));
    assert_eq!(listed.lines().count(), 6);
    for job in [2, 4] {
        rotor_rig(&["--index", &job.to_string()], &file, &out);
        let text = std::fs::read_to_string(out.join(format!("job_{job:04}/labels.yaml"))).unwrap();
        let labels: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
        let life = &labels["truth"]["life"];
        assert_eq!(life["life_s"].as_f64(), Some(2.5 * 3600.0 * job as f64));
        assert_eq!(life["onset_life_s"].as_f64(), Some(5.0 * 3600.0));
        assert_eq!(
            life["remaining_useful_life_s"].as_f64(),
            Some(36_000.0 - 9000.0 * job as f64)
        );
        // The surfaces as new before onset, at the life's 4 × at failure.
        let roughness = if job == 4 { 4.0 } else { 1.0 };
        assert_eq!(life["roughness"].as_f64(), Some(roughness), "job {job}");
        let faults = labels["truth"]["faults"].as_sequence().unwrap();
        assert_eq!(faults.len(), usize::from(job == 4), "job {job}");
        if job == 4 {
            assert!((faults[0]["length_m"].as_f64().unwrap() - 2.0e-3).abs() < 1e-12);
        }
        // The truth the run found: lab's mean slip, 3 % unloaded, less
        // under the load the run found (README "Realism levels": 1.5 % at
        // 700 rad/s).
        let slip = labels["truth"]["at_end"]["mean_slip"].as_f64().unwrap();
        assert!((0.005..0.03).contains(&slip), "{slip}");
    }
}
