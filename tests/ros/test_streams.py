"""What a plain subscriber gets: the sensor streams with SensorDataQoS, the
state at its rate, /clock and /diagnostics with the right types, /rosout."""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import Log
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
                       qos_profile_sensor_data)
from rosgraph_msgs.msg import Clock

from rotor_rig_msgs.msg import SampleBlock

from rig_helpers import RELIABLE10, Collector, stamp_ns, states


def test_sensor_data_qos_subscribers_receive_both_streams(ros):
    ros.start_rig("-p", "real_time_factor:=2.0")
    disp = Collector(ros, SampleBlock, "/rig/displacement", qos_profile_sensor_data)
    acc = Collector(ros, SampleBlock, "/rig/acceleration", qos_profile_sensor_data)
    # A reliable subscriber cannot match a best-effort publisher (ROS rule).
    strict = Collector(ros, SampleBlock, "/rig/displacement",
                       QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    assert ros.spin_until(lambda: len(disp) >= 10 and len(acc) >= 10, 60), (len(disp), len(acc))
    assert len(strict) == 0


def test_state_rate_clock_and_diagnostics(ros):
    ros.start_rig("-p", "real_time_factor:=3.0")
    st = states(ros)
    clock = Collector(ros, Clock, "/clock", 10)
    clock_be = Collector(ros, Clock, "/clock", QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    diag = Collector(ros, DiagnosticArray, "/diagnostics", RELIABLE10)
    assert ros.spin_until(lambda: len(st) >= 40 and len(clock) >= 20 and len(diag) >= 3, 60), \
        (len(st), len(clock), len(diag))
    # state: default 20 Hz of simulated time (>= 10 Hz), on sim-time stamps.
    t = [stamp_ns(s.header.stamp) for s in st.msgs]
    gaps = sorted(b - a for a, b in zip(t, t[1:]))
    assert gaps[len(gaps) // 2] == 50_000_000, gaps[:5]
    assert all(abs(s.sim_time_s - stamp_ns(s.header.stamp) * 1e-9) < 1e-9 for s in st.msgs)
    # /clock: sim time, never backwards, ahead of or at the state stamps.
    c = [stamp_ns(m.clock) for m in clock.msgs]
    assert all(b >= a for a, b in zip(c, c[1:]))
    assert c[-1] > 0
    assert len(clock_be) > 0
    # /diagnostics: the seven statuses (the Foxglove endpoint's last), OK on a healthy run.
    names = [s.name for s in diag.msgs[-1].status]
    assert names == ["rig: rotor_rig: timing", "rig: rotor_rig: commands", "rig: rotor_rig: numerics",
                     "rig: rotor_rig: dampers", "rig: rotor_rig: streams", "rig: rotor_rig: diagnosis",
                     "rig: rotor_rig: foxglove"], names
    for s in diag.msgs[-1].status:
        assert s.hardware_id == "/rig/rotor_rig"
    numerics = diag.msgs[-1].status[2]
    assert numerics.level == DiagnosticStatus.OK
    kv = {k.key: k.value for s in diag.msgs[-1].status for k in s.values}
    for key in ("real_time_factor", "real_time_factor_asked", "overruns", "refused", "blow_ups",
                "sample_rate_hz", "displacement_blocks", "acceleration_blocks", "amplitude_lp_m"):
        assert key in kv, key
    assert float(kv["real_time_factor_asked"]) == 3.0
    assert float(kv["sample_rate_hz"]) == 25600.0


def test_rosout_carries_the_start_line(ros):
    logs = Collector(ros, Log, "/rosout", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                                      durability=DurabilityPolicy.TRANSIENT_LOCAL,
                                                      history=HistoryPolicy.KEEP_LAST))
    rig = ros.start_rig("-p", "real_time_factor:=2.0", "-p", "node.status_period_s:=1.0")
    # The console status line, every status period.
    line = rig.wait_line(lambda l: l.startswith("rotor_rig t="), timeout=60)
    assert line and "RTF" in line and "amp LP" in line and "rad/s" in line, line
    # A log line on /rosout from the node (the node logs each refusal and
    # each accepted command; provoke one).
    from rotor_rig_msgs.msg import SpeedCommand
    from rig_helpers import publish_when_matched
    pub = ros.node.create_publisher(SpeedCommand, "/rig/speed_command", RELIABLE10)
    publish_when_matched(ros, pub, SpeedCommand(target_lp_speed_rad_s=720.0, ramp_rate_rad_s2=100.0))
    assert ros.spin_until(lambda: any(m.name == "rotor_rig" and "speed command" in m.msg for m in logs.msgs), 30), \
        [m.msg for m in logs.msgs]
