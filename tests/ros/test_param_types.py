"""A parameter's type is fixed, as in rclcpp: an integer for a double
parameter is refused at start-up and on a live set alike, with the same
reason (write 2.0)."""

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters

from rig_helpers import NS, NODE
from test_params import _call, _get

FQ = f"{NS}/{NODE}"
# rclcpp's words, at start (with a hint) and live
REASON = "Wrong parameter type, parameter real_time_factor is of type double, setting it to integer is not allowed"


def test_integer_for_a_double_is_refused_at_start(ros):
    rig = ros.start_rig("-p", "real_time_factor:=2", wait_ready=False)
    assert rig.finish() == 2
    assert any(REASON in line and "write 2.0" in line for line in rig.output()), rig.output()


def test_integer_for_a_double_is_refused_live_with_the_same_reason(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    integer = Parameter(name="real_time_factor",
                        value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=2))
    r = _call(ros, SetParameters, f"{FQ}/set_parameters", SetParameters.Request(parameters=[integer]))
    assert [(x.successful, x.reason) for x in r.results] == [(False, REASON + ".")]
    assert _get(ros, ["real_time_factor"]) == [4.0]
