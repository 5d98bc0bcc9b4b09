//! `rotor-rig interface`: the topic table for a rig, checked against what
//! the rig is by hand: the presets' three supports give 10 displacement and
//! 6 acceleration channels, `config/four_supports.yaml`'s four give 12 and 8
//! (two disc probes per disc and two sensors per support, PHYSICS.md §1,
//! docs/ROS.md "Sample blocks"); QoS and directions as docs/ROS.md's topic
//! table prints them.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn interface(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .arg("interface")
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn topic<'a>(table: &'a Value, name: &str) -> &'a Value {
    table["topics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == name)
        .unwrap_or_else(|| panic!("no topic {name} in {table}"))
}

fn channels(table: &Value, set: &str) -> Vec<String> {
    topic(table, set)["sensor_set"]["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect()
}

/// `NAME_x NAME_y` of each support, in support order.
fn pairs(supports: &[&str]) -> Vec<String> {
    supports
        .iter()
        .flat_map(|s| [format!("{s}_x"), format!("{s}_y")])
        .collect()
}

#[test]
fn the_four_support_rig_has_twelve_probes_and_eight_accelerometers() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/four_supports.yaml");
    let table = interface(&["--preset", path.to_str().unwrap()]);
    let supports = ["lp_front", "lp_rear", "hp_front", "hp_rear"];
    assert_eq!(table["supports"], serde_json::json!(supports));
    let disp = channels(&table, "displacement");
    assert_eq!(disp.len(), 12);
    assert_eq!(
        disp[..4],
        ["lp_disc_x", "lp_disc_y", "hp_disc_x", "hp_disc_y"]
    );
    assert_eq!(disp[4..], pairs(&supports)[..]);
    assert_eq!(channels(&table, "acceleration"), pairs(&supports));
    assert_eq!(
        channels(&table, "keyphasor"),
        ["lp_keyphasor", "hp_keyphasor"]
    );
}

#[test]
fn the_preset_table_names_types_qos_and_directions() {
    let table = interface(&["--preset", "sfd", "--namespace", "/other"]);
    assert_eq!(channels(&table, "displacement").len(), 10);
    assert_eq!(
        channels(&table, "acceleration"),
        pairs(&["lp_front", "lp_rear", "hp_front"])
    );
    let disp = topic(&table, "displacement");
    assert_eq!(disp["full_name"], "/other/displacement");
    assert_eq!(disp["type"], "rotor_rig_msgs/msg/SampleBlock");
    assert_eq!(disp["sensor_set"]["unit"], "m");
    assert_eq!(disp["sensor_set"]["frame_id"], "displacement_probes");
    assert_eq!(
        disp["qos"],
        serde_json::json!({"reliability": "best_effort", "durability": "volatile",
                           "history": "keep_last", "depth": 50})
    );
    assert_eq!(topic(&table, "acceleration")["sensor_set"]["unit"], "m/s^2");
    let truth = topic(&table, "truth");
    assert_eq!(truth["type"], "rotor_rig_msgs/msg/RigTruth");
    assert_eq!(truth["qos"]["durability"], "transient_local");
    assert_eq!(truth["writer"], "session");
    let state = topic(&table, "state");
    assert_eq!(state["qos"]["reliability"], "reliable");
    assert_eq!(state["qos"]["durability"], "volatile");
    assert_eq!(state["node"], "publisher");
    // Absolute names stay absolute.
    assert_eq!(topic(&table, "/clock")["full_name"], "/clock");
    assert_eq!(topic(&table, "/clock")["qos"]["depth"], 1);
    assert_eq!(topic(&table, "/diagnostics")["writer"], "node");
    // The commands are the node's subscriptions; the reports deep.
    for command in ["speed_command", "sfd_enable", "defect_command"] {
        assert_eq!(topic(&table, command)["node"], "subscriber", "{command}");
        assert_eq!(topic(&table, command)["qos"]["depth"], 10, "{command}");
    }
    assert_eq!(topic(&table, "fault_reports")["qos"]["depth"], 100);
    // Only the sensor sets carry channels.
    let with_sets = table["topics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| !t["sensor_set"].is_null())
        .count();
    assert_eq!(with_sets, 3);
}

#[test]
fn a_rig_that_does_not_load_is_an_error_naming_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_rotor-rig"))
        .args(["interface", "--preset", "no_such_preset", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no_such_preset"), "{err}");
}
