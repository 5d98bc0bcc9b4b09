"""300 set_parameters calls at once (30 clients x 10 calls, default client
QoS, every call sent before any answer): the node answers them all, and at
least as many as an rclpy node's parameter services answer on the same
load in the same run.

Robust on a loaded machine by design: the waits end on progress, not on a
fixed time (a call still being answered is waited for; a call that stopped
being answered ends the wait after QUIET_S), and the rclpy peer is stopped
by closing its stdin (it leaves its loop, destroys its node and exits),
not by a signal racing rclpy's own handlers; the peer's exit is waited for
generously and, should it hang, it is killed: its answers were counted
already, so its teardown cannot fail the test."""

import subprocess
import sys
import time

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters

CLIENTS, CALLS = 30, 10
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


def _load(ros, fq: str) -> int:
    """Calls answered of CLIENTS x CALLS sets of node.status_period_s."""
    clients = [ros.node.create_client(SetParameters, f"{fq}/set_parameters") for _ in range(CLIENTS)]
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


def test_300_concurrent_sets_are_all_answered_and_no_fewer_than_by_rclpy(ros):
    ros.start_rig("-p", "real_time_factor:=1.0")
    peer = subprocess.Popen([sys.executable, "-c", RCLPY_PEER], env=ros.env(), stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
    try:
        assert peer.stdout.readline().startswith("READY")
        by_rclpy = _load(ros, "/load/rclpy_peer")
        by_node = _load(ros, "/rig/rotor_rig")
    finally:
        _stop_peer(peer)
    print(f"answered of {CLIENTS * CALLS}: rotor_rig_node {by_node}, rclpy {by_rclpy}")
    assert by_node >= by_rclpy, (by_node, by_rclpy)
    assert by_node == CLIENTS * CALLS, (by_node, by_rclpy)
