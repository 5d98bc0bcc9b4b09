//! `rotor-rig record`: a short scenario into a rosbag2 (MCAP) bag, read
//! back with the mcap crate: topics, types, schemas, QoS metadata, exact
//! message counts, contiguous stamps, and the data against a direct run of
//! the library session.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use rotor_measurement::SensorSet;
use rotor_scenario::Scenario;
use rotor_session::diagnosis::RigTruth;
use rotor_session::interface::{Clock, RigState, SampleBlock, Topic};
use rotor_session::session::{Outputs, RigSession};
use rotor_session::RigSetup;

/// 0.5 s: hold 700 rad/s, ramp to 720, the defect removed at 0.25 s.
pub const SCENARIO: &str = "description: record test\n\
rig: defect\n\
duration: 0.5\n\
speed:\n\
  - { hold: 700.0, for: 0.2 }\n\
  - { ramp: 720.0, rate: 100.0 }\n\
events:\n\
  - { at: 0.25, defect: { present: false } }\n";

fn cdr<T: serde::de::DeserializeOwned>(data: &[u8]) -> T {
    assert_eq!(&data[..4], &[0, 1, 0, 0], "CDR little-endian encapsulation");
    cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&data[4..])
        .expect("CDR")
        .0
}

/// `rotor-rig record --scenario SCENARIO --out BAG`, which must succeed.
fn record(scenario: &std::ffi::OsStr, bag: &Path) {
    record_with(scenario, bag, &[]);
}

/// [`record`] with more arguments.
fn record_with(scenario: &std::ffi::OsStr, bag: &Path, extra: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .arg("record")
        .args(extra)
        .arg("--scenario")
        .arg(scenario)
        .arg("--out")
        .arg(bag)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[derive(Default)]
struct Collect {
    blocks: Vec<(&'static Topic, SampleBlock)>,
    states: Vec<RigState>,
    clocks: Vec<Clock>,
}

impl Outputs for Collect {
    fn block(&mut self, topic: &'static Topic, _set: &'static SensorSet, msg: SampleBlock) {
        self.blocks.push((topic, msg));
    }
    fn state(&mut self, msg: RigState) {
        self.states.push(msg);
    }
    fn clock(&mut self, msg: Clock) {
        self.clocks.push(msg);
    }
}

#[test]
fn a_recorded_bag_holds_the_node_topics_with_exact_counts_and_stamps() {
    let dir = tempfile::tempdir().unwrap();
    let scenario_path = dir.path().join("short.yaml");
    std::fs::write(&scenario_path, SCENARIO).unwrap();
    let bag = dir.path().join("bag");
    record(scenario_path.as_os_str(), &bag);
    let mcap_path = bag.join("bag_0.mcap");
    let bytes = std::fs::read(&mcap_path).unwrap();

    // Expected: 0.5 s = 25 600 steps = 12 800 samples = 25 blocks of 512;
    // states at 20 Hz including both ends: 11; /clock per 10 ms tick: 50.
    let expected: BTreeMap<&str, (usize, &str)> = [
        ("/rig/displacement", (25, "rotor_rig_msgs/msg/SampleBlock")),
        ("/rig/acceleration", (25, "rotor_rig_msgs/msg/SampleBlock")),
        ("/rig/keyphasor", (25, "rotor_rig_msgs/msg/SampleBlock")),
        ("/rig/state", (11, "rotor_rig_msgs/msg/RigState")),
        ("/clock", (50, "rosgraph_msgs/msg/Clock")),
        ("/rig/truth", (11, "rotor_rig_msgs/msg/RigTruth")),
    ]
    .into_iter()
    .collect();

    let summary = mcap::Summary::read(&bytes).unwrap().expect("summary");
    let mut by_topic: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for ch in summary.channels.values() {
        let (_, ty) = expected[ch.topic.as_str()];
        let schema = ch.schema.as_ref().expect("schema");
        assert_eq!(schema.name, ty);
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(ch.message_encoding, "cdr");
        let qos = &ch.metadata["offered_qos_profiles"];
        let reliable =
            ch.topic.ends_with("state") || ch.topic.ends_with("truth") || ch.topic == "/clock";
        assert!(
            qos.contains(if reliable {
                "reliability: reliable"
            } else {
                "reliability: best_effort"
            }),
            "{qos}"
        );
        // The truth stays for late joiners (docs/ROS.md, "Ground truth").
        let durability = if ch.topic.ends_with("truth") {
            "durability: transient_local"
        } else {
            "durability: volatile"
        };
        assert!(qos.contains(durability), "{}: {qos}", ch.topic);
        let text = String::from_utf8(schema.data.to_vec()).unwrap();
        assert!(text.contains("MSG: builtin_interfaces/Time"), "{text}");
    }
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.log_time, m.publish_time);
        by_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.to_vec()));
    }
    for (topic, (n, _)) in &expected {
        assert_eq!(by_topic[*topic].len(), *n, "{topic}");
    }

    // Blocks: stamp b x 20 ms exactly, log time = stamp.
    for topic in ["/rig/displacement", "/rig/acceleration", "/rig/keyphasor"] {
        for (b, (log, data)) in by_topic[topic].iter().enumerate() {
            let msg: SampleBlock = cdr(data);
            assert_eq!(msg.header.stamp.to_nanos() as u64, *log);
            assert_eq!(*log, b as u64 * 20_000_000, "{topic} block {b}");
            assert_eq!(msg.samples_per_channel, 512);
            assert_eq!(msg.data.len(), 512 * msg.channel_names.len());
        }
    }
    // States every 50 ms from 0 to 0.5 s, each with its truth at the same
    // stamp; the truth follows the scenario: the defect is there up to
    // 0.25 s, then gone.
    let states: Vec<RigState> = by_topic["/rig/state"].iter().map(|(_, d)| cdr(d)).collect();
    let truths: Vec<RigTruth> = by_topic["/rig/truth"].iter().map(|(_, d)| cdr(d)).collect();
    assert_eq!(truths.len(), states.len());
    for (j, (s, t)) in states.iter().zip(&truths).enumerate() {
        assert_eq!(s.header.stamp.to_nanos(), j as i64 * 50_000_000);
        assert_eq!(t.header.stamp, s.header.stamp);
        assert_eq!(
            t.defects.len(),
            usize::from(j <= 5),
            "truth {j} at {} s",
            t.sim_time_s
        );
        if let Some(d) = t.defects.first() {
            assert!(d.depth_m > 0.0 && d.span_rad > 0.0);
            assert!(t.inner_defect_freq_hz > 0.0);
            assert_eq!(d.line_hz, t.inner_defect_freq_hz);
        }
    }
    assert_eq!(states[0].lp_speed_rad_s, 700.0);
    assert!((states[10].lp_speed_rad_s - 720.0).abs() < 1e-9);
    let clocks: Vec<Clock> = by_topic["/clock"].iter().map(|(_, d)| cdr(d)).collect();
    for (k, c) in clocks.iter().enumerate() {
        assert_eq!(c.clock.to_nanos(), (k as i64 + 1) * 10_000_000);
    }

    // metadata.yaml: rosbag2 version 9, the counts per topic.
    let meta: serde_yaml::Value =
        serde_yaml::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap()).unwrap();
    let info = &meta["rosbag2_bagfile_information"];
    assert_eq!(info["version"], 9);
    assert_eq!(info["storage_identifier"], "mcap");
    assert_eq!(info["relative_file_paths"][0], "bag_0.mcap");
    assert_eq!(info["message_count"], 25 + 25 + 25 + 11 + 50 + 11);
    assert_eq!(info["starting_time"]["nanoseconds_since_epoch"], 0);
    assert_eq!(info["duration"]["nanoseconds"], 500_000_000);
    for t in info["topics_with_message_count"].as_sequence().unwrap() {
        let name = t["topic_metadata"]["name"].as_str().unwrap();
        let (n, ty) = expected[name];
        assert_eq!(t["message_count"], n as u64, "{name}");
        assert_eq!(t["topic_metadata"]["type"], ty);
        assert!(t["topic_metadata"]["offered_qos_profiles"][0]["depth"].is_u64());
    }

    // The same scenario through the library session directly: the bag holds
    // exactly these messages (same seed, same ticks).
    let sc = Scenario::from_file(&scenario_path).unwrap();
    let setup = RigSetup::load(sc.rig.as_deref().unwrap_or("defect"), &sc.set).unwrap();
    let mut session = RigSession::new(&setup, Some(&sc), 0).unwrap();
    let mut direct = Collect::default();
    while let Some(left) = session.scenario_remaining_steps().filter(|&n| n > 0) {
        let steps = session.steps_for(setup.node.tick_period_s).min(left).max(1);
        session.tick(steps, &mut direct).unwrap();
    }
    let disp: Vec<SampleBlock> = by_topic["/rig/displacement"]
        .iter()
        .map(|(_, d)| cdr(d))
        .collect();
    let direct_disp: Vec<&SampleBlock> = direct
        .blocks
        .iter()
        .filter(|(t, _)| *t == Topic::of_set(SensorSet::DISPLACEMENT))
        .map(|(_, m)| m)
        .collect();
    assert_eq!(disp.len(), direct_disp.len());
    for (a, b) in disp.iter().zip(direct_disp) {
        assert_eq!(a, b);
    }
    assert_eq!(states, direct.states);
    assert_eq!(clocks, direct.clocks);
    assert!(Path::new(&mcap_path).exists());
}

/// The LP disc's RMS orbit radius over the displacement blocks stamped in
/// [from, to) seconds.
fn lp_orbit(blocks: &[SampleBlock], from: f64, to: f64) -> f64 {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for b in blocks {
        let t = b.header.stamp.to_nanos() as f64 * 1e-9;
        if t >= from && t < to {
            let n = b.samples_per_channel as usize;
            let at = |name: &str| b.channel_names.iter().position(|c| c == name).unwrap();
            let (cx, cy) = (at("lp_disc_x"), at("lp_disc_y"));
            x.extend_from_slice(&b.data[cx * n..(cx + 1) * n]);
            y.extend_from_slice(&b.data[cy * n..(cy + 1) * n]);
        }
    }
    rotor_analysis::rms::orbit_rms(&x, &y).unwrap()
}

#[test]
fn dampers_switched_on_at_the_resonance_record_through_and_take_the_orbit_down() {
    // config/scenarios/sfd_on_at_resonance.yaml: 385 rad/s, the three SFDs
    // switched on at 2 s with the LP rear journal beyond its clearance.
    // The SFD-on run-up has 71 µm there against 265 µm off (x0.27).
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../config/scenarios/sfd_on_at_resonance.yaml"
    );
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("bag");
    record(scenario.as_ref(), &bag);
    let mcap_file = std::fs::read_dir(&bag)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "mcap"))
        .expect("an MCAP file in the bag");
    let bytes = std::fs::read(mcap_file).unwrap();
    let (mut blocks, mut states) = (Vec::new(), Vec::<RigState>::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            "/rig/displacement" => blocks.push(cdr::<SampleBlock>(&m.data)),
            "/rig/state" => states.push(cdr(&m.data)),
            _ => {}
        }
    }
    let (before, after) = (lp_orbit(&blocks, 1.6, 2.0), lp_orbit(&blocks, 3.6, 4.0));
    println!("LP orbit {:.1} µm -> {:.1} µm", before * 1e6, after * 1e6);
    assert!(
        (0.15..=0.45).contains(&(after / before)),
        "{before} -> {after}"
    );
    for s in &states {
        let on = s.sim_time_s > 2.0 + 1e-9;
        assert_eq!(s.sfd_enabled, [on; 3], "{}", s.sim_time_s);
    }
    // The ground truth shows the journals beyond the clearance before the
    // switch and back inside the limit at the end.
    let at = |t: f64| {
        states
            .iter()
            .find(|s| (s.sim_time_s - t).abs() < 1e-6)
            .unwrap()
    };
    assert_eq!(at(2.0).support_names[1], "lp_rear");
    assert!(at(2.0).sfd_max_eccentricity[1] > 1.0);
    let last = states.last().unwrap();
    assert!(
        last.sfd_max_eccentricity[1] < 0.95,
        "{}",
        last.sfd_max_eccentricity[1]
    );
}

/// `record` on `config/four_supports.yaml` with its fourth damper on: the
/// bag's states carry four dampers, the sensor sets the fourth support's
/// channels, and the keyphasor set is there.
#[test]
fn a_four_support_rig_records_four_dampers_and_its_channels() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("hold.yaml");
    std::fs::write(
        &scenario,
        "description: hold\nduration: 0.1\nspeed:\n  - { hold: 250.0, for: 0.1 }\n",
    )
    .unwrap();
    let rig = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../config/four_supports.yaml"
    );
    let bag = dir.path().join("bag");
    let extra = [
        "--quiet",
        "--preset",
        rig,
        "--set",
        "dampers.hp_rear.enabled=true",
    ];
    record_with(scenario.as_os_str(), &bag, &extra);
    let bytes = std::fs::read(bag.join("bag_0.mcap")).unwrap();
    let mut first: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        first
            .entry(m.channel.topic.clone())
            .or_insert_with(|| m.data.to_vec());
    }
    let state: RigState = cdr(&first["/rig/state"]);
    assert_eq!(
        state.support_names,
        ["lp_front", "lp_rear", "hp_front", "hp_rear"]
    );
    assert_eq!(state.sfd_enabled, [false, false, false, true]);
    assert_eq!(state.sfd_max_eccentricity.len(), 4);
    let names = |topic: &str| cdr::<SampleBlock>(&first[topic]).channel_names;
    assert_eq!(names("/rig/displacement").len(), 12);
    let accel = names("/rig/acceleration");
    assert_eq!(accel.len(), 8);
    assert_eq!(accel[6..], ["hp_rear_x", "hp_rear_y"]);
    assert_eq!(names("/rig/keyphasor"), ["lp_keyphasor", "hp_keyphasor"]);
}
