"""300 set_parameters calls at once (30 clients x 10 calls, default client
QoS, every call sent before any answer): the node answers them all, and at
least as many as an rclpy node's parameter services answer on the same
load in the same run."""

import subprocess
import sys
import time

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters

CLIENTS, CALLS = 30, 10
RCLPY_PEER = """
import rclpy
rclpy.init()
node = rclpy.create_node("rclpy_peer", namespace="/load")
node.declare_parameter("node.status_period_s", 5.0)
print("READY", flush=True)
rclpy.spin(node)
"""


def _load(ros, fq: str, timeout: float = 30.0) -> int:
    """Calls answered of CLIENTS x CALLS sets of node.status_period_s."""
    clients = [ros.node.create_client(SetParameters, f"{fq}/set_parameters") for _ in range(CLIENTS)]
    for c in clients:
        assert c.wait_for_service(timeout_sec=30), fq
    futures = []
    for i in range(CALLS):
        for k, c in enumerate(clients):
            value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=1.0 + i * CLIENTS + k)
            req = SetParameters.Request(parameters=[Parameter(name="node.status_period_s", value=value)])
            futures.append(c.call_async(req))
    ros.spin_until(lambda: all(f.done() for f in futures), timeout)
    answered = sum(f.done() for f in futures)
    for c in clients:
        ros.node.destroy_client(c)
    return answered


def test_300_concurrent_sets_are_all_answered_and_no_fewer_than_by_rclpy(ros):
    ros.start_rig("-p", "real_time_factor:=1.0")
    peer = subprocess.Popen([sys.executable, "-c", RCLPY_PEER], env=ros.env(), stdout=subprocess.PIPE, text=True)
    try:
        assert peer.stdout.readline().startswith("READY")
        by_rclpy = _load(ros, "/load/rclpy_peer")
        by_node = _load(ros, "/rig/rotor_rig")
    finally:
        peer.terminate()
        peer.wait(timeout=10)
    print(f"answered of {CLIENTS * CALLS}: rotor_rig_node {by_node}, rclpy {by_rclpy}")
    assert by_node >= by_rclpy, (by_node, by_rclpy)
    assert by_node == CLIENTS * CALLS, (by_node, by_rclpy)
