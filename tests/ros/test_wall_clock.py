"""On the wall-clock time base (the node started at real_time_factor 1)
stamps never run ahead of the wall clock: a live real_time_factor above 1
(or 0, free running) is refused with the reason, slowing down is taken, and
the stamps stay at or behind the wall clock."""

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters

from rotor_rig_msgs.msg import SampleBlock

from rig_helpers import DEEP_SENSOR_QOS, NS, now_ns, stamp_ns
from test_params import _call, _get

FQ = "/rig/rotor_rig"


def _set_rtf(ros, f):
    p = Parameter(name="real_time_factor", value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=f))
    r = _call(ros, SetParameters, f"{FQ}/set_parameters", SetParameters.Request(parameters=[p]))
    return r.results[0]


def test_wall_clock_stamps_never_run_ahead_of_the_wall_clock(ros):
    ros.start_rig()  # real time: wall-clock time base
    # (block end stamp, wall clock at arrival) of each displacement block
    seen = []
    ros.node.create_subscription(SampleBlock, f"{NS}/displacement", lambda b: seen.append(
        (stamp_ns(b.header.stamp) + round(1e9 * b.samples_per_channel / b.sample_rate_hz), now_ns())),
        DEEP_SENSOR_QOS)
    for f in (1000.0, 2.0, 0.0):
        r = _set_rtf(ros, f)
        assert not r.successful and "ahead of the wall clock" in r.reason and "restart with" in r.reason, r.reason
    assert _get(ros, ["real_time_factor"]) == [1.0]
    assert _set_rtf(ros, 0.5).successful
    assert _set_rtf(ros, 1.0).successful
    seen.clear()
    assert ros.spin_until(lambda: len(seen) >= 50, 30)
    # a tick simulates node.tick_period_s (10 ms) at its start, so a block
    # may go out up to one tick before the wall clock reaches its end stamp;
    # more than that is stamping the future
    ahead = max(end - arrived for end, arrived in seen)
    assert ahead < 10_000_000 + 3_000_000, f"stamps up to {ahead / 1e6:.1f} ms ahead of the wall clock"
