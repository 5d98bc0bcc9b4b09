"""300 set_parameters calls at once (30 clients x 10 calls, every call sent
before any answer): the node reads and answers them all, and with the
default client QoS it answers at least as many as an rclpy node's
parameter services on the same load in the same run.

Robust on a loaded machine by design:
- "all answered" measures the server: every client keeps every reply of
  the run (reply history CLIENTS x CALLS), so a test process starved of
  CPU cannot lose a reply itself. With the default depth 10, every reply
  reaching every client, a client loses replies whenever its process does
  not take them for 10 replies' time, whatever the server does; there the
  node's reply pacing makes the difference, and the test asks only for no
  fewer answers than rclpy's (measured at a load average of 10 on 2 cores:
  the node 274-300 of 300, rclpy 18-47; the node unpaced: 14). The pacing's
  timing is checked in ros2_glue's parameters::replies tests.
- the waits end on progress, not on a fixed time (a call still being
  answered is waited for; the wait ends QUIET_S after the last answer);
- the rclpy peer is stopped by closing its stdin (it leaves its loop,
  destroys its node and exits), not by a signal racing rclpy's own
  handlers; its exit is waited for generously and, should it hang, it is
  killed: its answers were counted already, so its teardown cannot fail
  the test."""

import subprocess
import sys
import time

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_services_default

CLIENTS, CALLS = 30, 10
# Every client holds every reply of the run (each reply reaches every client).
CLIENT_QOS = QoSProfile(depth=CLIENTS * CALLS, reliability=ReliabilityPolicy.RELIABLE,
                        history=HistoryPolicy.KEEP_LAST)
# The wait for answers ends QUIET_S after the last one came (or at once
# when all came), and in any case after LONGEST_S.
QUIET_S = 15.0
LONGEST_S = 180.0
RCLPY_PEER = """
import sys, threading
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node("rclpy_peer", namespace="/load")
node.declare_parameter("node.status_period_s", 5.0)
done = threading.Event()
threading.Thread(target=lambda: (sys.stdin.read(), done.set()), daemon=True).start()
executor = SingleThreadedExecutor()
executor.add_node(node)
print("READY", flush=True)
while not done.is_set():
    executor.spin_once(timeout_sec=0.1)
executor.shutdown()
node.destroy_node()
rclpy.shutdown()
"""


def _wait_answers(ros, futures) -> int:
    """Spin until every future is done, or none got done for QUIET_S."""
    start = last_progress = time.monotonic()
    done = 0
    while time.monotonic() - start < LONGEST_S:
        now_done = sum(f.done() for f in futures)
        if now_done == len(futures):
            return now_done
        if now_done > done:
            done, last_progress = now_done, time.monotonic()
        elif time.monotonic() - last_progress > QUIET_S:
            break
        ros.executor.spin_once(timeout_sec=0.05)
    return sum(f.done() for f in futures)


def _load(ros, fq: str, qos) -> int:
    """Calls answered of CLIENTS x CALLS sets of node.status_period_s."""
    clients = [ros.node.create_client(SetParameters, f"{fq}/set_parameters", qos_profile=qos)
               for _ in range(CLIENTS)]
    try:
        for c in clients:
            assert c.wait_for_service(timeout_sec=60), fq
        futures = []
        for i in range(CALLS):
            for k, c in enumerate(clients):
                value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=1.0 + i * CLIENTS + k)
                req = SetParameters.Request(parameters=[Parameter(name="node.status_period_s", value=value)])
                futures.append(c.call_async(req))
        return _wait_answers(ros, futures)
    finally:
        for c in clients:
            ros.node.destroy_client(c)


def _stop_peer(peer: subprocess.Popen) -> None:
    """Close the peer's stdin (its signal to leave), wait, kill if hung."""
    try:
        peer.stdin.close()
    except OSError:
        pass
    try:
        peer.wait(timeout=60)
    except subprocess.TimeoutExpired:
        peer.kill()
        peer.wait(timeout=30)


def _answered(ros, qos) -> tuple[int, int]:
    """Calls answered by (the node, an rclpy node) under the same load."""
    rig = ros.start_rig("-p", "real_time_factor:=1.0")
    peer = subprocess.Popen([sys.executable, "-c", RCLPY_PEER], env=ros.env(), stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
    try:
        assert peer.stdout.readline().startswith("READY")
        by_rclpy = _load(ros, "/load/rclpy_peer", qos)
        by_node = _load(ros, "/rig/rotor_rig", qos)
    finally:
        _stop_peer(peer)
    unsent = [line for line in rig.output() if "reply could not be sent" in line]
    assert not unsent, unsent
    print(f"answered of {CLIENTS * CALLS}: rotor_rig_node {by_node}, rclpy {by_rclpy}")
    return by_node, by_rclpy


def test_300_concurrent_sets_are_all_answered(ros):
    by_node, by_rclpy = _answered(ros, CLIENT_QOS)
    assert by_node == CLIENTS * CALLS, (by_node, by_rclpy)


def test_300_concurrent_sets_to_default_qos_clients_no_fewer_answered_than_by_rclpy(ros):
    by_node, by_rclpy = _answered(ros, qos_profile_services_default)
    assert by_node >= by_rclpy, (by_node, by_rclpy)
    assert by_node > 0
