//! `rotor_rig_node`'s own output (help, version, `--print-config`) on a
//! closed pipe and on a full device: a quiet exit 141 or a message and a
//! non-zero status, never a panic (exit 101). The running node's console
//! is covered in tests/ros/test_console.py (it needs DDS).

use std::process::{Command, Output};

fn node_with_stdout(args: &[&str], stdout: std::process::Stdio) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rotor_rig_node"))
        .args(args)
        .stdout(stdout)
        .output()
        .expect("runs")
}

fn closed_pipe() -> std::process::Stdio {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    writer.into()
}

fn full_device() -> std::process::Stdio {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full")
        .into()
}

const PRINTING: [&[&str]; 3] = [&["--print-config"], &["--help"], &["--version"]];

#[test]
fn a_closed_stdout_ends_the_node_quietly_as_sigpipe_would() {
    for args in PRINTING {
        let out = node_with_stdout(args, closed_pipe());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(141), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?}: quiet, got {stderr}");
    }
}

#[test]
fn a_full_stdout_is_an_error_with_a_message_not_a_panic() {
    for args in PRINTING {
        let out = node_with_stdout(args, full_device());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains("cannot write to stdout") && stderr.contains("No space left"),
            "{args:?}: {stderr}"
        );
    }
}
