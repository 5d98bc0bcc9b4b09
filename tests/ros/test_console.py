"""The running node's console (READY, status and FINAL lines) on a closed
pipe or a full device: the node stops cleanly, quietly with status 141 for a
closed reader, with a message and status 1 for a full device; never a panic
(101)."""

import os
import subprocess

from conftest import NODE_BINARY


def _run_node(ros, stdout, *args):
    return subprocess.run([str(NODE_BINARY), "--duration-s", "20", *args, "--ros-args",
                           "-p", "node.status_period_s:=0.2"],
                          stdout=stdout, stderr=subprocess.PIPE, env=ros.env({}), timeout=60, text=True)


def test_node_stops_quietly_when_its_stdout_reader_is_gone(ros):
    # before the first line (READY)
    reader, writer = os.pipe()
    os.close(reader)
    try:
        proc = _run_node(ros, writer)
    finally:
        os.close(writer)
    assert proc.returncode == 141, proc.stderr[-2000:]
    assert "panicked" not in proc.stderr, proc.stderr[-2000:]


def test_node_stops_quietly_when_its_reader_has_read_enough(ros):
    # `rotor_rig_node | head -1`: READY read, then the reader exits; the next
    # status line (0.2 s later) finds the pipe closed.
    proc = subprocess.Popen([str(NODE_BINARY), "--duration-s", "20", "--ros-args",
                             "-p", "node.status_period_s:=0.2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ros.env({}), text=True)
    try:
        first = proc.stdout.readline()
        proc.stdout.close()
        code = proc.wait(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
    stderr = proc.stderr.read()
    assert first.startswith("READY "), first
    assert code == 141, stderr[-2000:]
    assert "stdout cannot be written: shutting down" in stderr, stderr[-2000:]
    assert "panicked" not in stderr


def test_node_reports_a_full_stdout_and_stops(ros):
    with open("/dev/full", "w") as full:
        proc = _run_node(ros, full)
    assert proc.returncode == 1, proc.stderr[-2000:]
    assert "cannot write to stdout: No space left on device" in proc.stderr, proc.stderr[-2000:]
    assert "panicked" not in proc.stderr
