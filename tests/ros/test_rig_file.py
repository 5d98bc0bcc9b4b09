"""The node on a rig file (`-p preset:=config/four_supports.yaml`): its
state carries the file's four supports and dampers, the fourth damper
switches (topic and parameter), the sensor sets carry the fourth support's
channels and the keyphasors pulse once per revolution."""

from pathlib import Path

from rclpy.parameter import Parameter
from rcl_interfaces.srv import SetParameters

from rotor_rig_msgs.msg import SfdEnable

from rig_helpers import (RATE, RELIABLE10, blocks, channel, latest_state, publish_when_matched, rig_interface,
                         states, wait_contiguous)

FOUR = str(Path(__file__).resolve().parents[2] / "config" / "four_supports.yaml")
NAMES = ["lp_front", "lp_rear", "hp_front", "hp_rear"]


def test_a_four_support_rig_file_runs_and_switches_its_fourth_damper(ros):
    ros.start_rig("-p", f"preset:={FOUR}", "-p", "real_time_factor:=2.0")
    st = states(ros)
    acc = blocks(ros, "acceleration")
    keys = blocks(ros, "keyphasor")
    first = latest_state(ros, st, lambda s: s.sim_time_s > 0.1)
    assert list(first.support_names) == NAMES
    assert list(first.sfd_enabled) == [False] * 4
    assert len(first.sfd_max_eccentricity) == 4
    # The fourth damper by the topic (four switches) ...
    pub = ros.node.create_publisher(SfdEnable, "/rig/sfd_enable", RELIABLE10)
    publish_when_matched(ros, pub, SfdEnable(enabled=[False, False, False, True]))
    latest_state(ros, st, lambda s: list(s.sfd_enabled) == [False, False, False, True])
    # ... and off again by its parameter.
    client = ros.node.create_client(SetParameters, "/rig/rotor_rig/set_parameters")
    assert client.wait_for_service(timeout_sec=30)
    future = client.call_async(SetParameters.Request(
        parameters=[Parameter("dampers.hp_rear.enabled", value=False).to_parameter_msg()]))
    assert ros.spin_until(future.done, timeout=30)
    assert future.result().results[0].successful, future.result().results[0].reason
    latest_state(ros, st, lambda s: list(s.sfd_enabled) == [False] * 4)
    # The sensor sets follow the supports; the keyphasors pulse at the LP
    # rate (314.159 rad/s: one pulse per 20 ms, 10 in 0.2 s).
    run = wait_contiguous(ros, acc, 2)
    assert list(run[0].channel_names)[6:] == ["hp_rear_x", "hp_rear_y"]
    # ... as the interface table has them for this rig file.
    assert list(run[0].channel_names) == rig_interface.channels("acceleration", FOUR)
    pulses = channel(wait_contiguous(ros, keys, 10), "lp_keyphasor")
    rising = ((pulses[1:] >= 0.5) & (pulses[:-1] < 0.5)).sum()
    expected = 314.159 / (2 * 3.141592653589793) * len(pulses) / RATE
    assert abs(rising - expected) <= 1, (rising, expected)
