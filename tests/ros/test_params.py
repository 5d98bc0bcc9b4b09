"""Parameters through the standard services: every configuration value is
listed and readable, the live ones can be set, the others and bad values
are refused with the reason; params files and -p overrides."""

import subprocess
import time
from pathlib import Path

import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters, SetParametersAtomically

from conftest import NODE_BINARY
from rig_helpers import latest_state, states, truths

FQ = "/rig/rotor_rig"


def _flatten(tree, prefix=""):
    out = {}
    for k, v in tree.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, name + "."))
        else:
            out[name] = _number(v)
    return out


def _number(v):
    """PyYAML reads YAML 1.1, where `1e-6` (no dot) is a string."""
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return v
    return v


def _config(*ros_args):
    text = subprocess.run([str(NODE_BINARY), "--print-config", "--ros-args", *ros_args], check=True,
                          capture_output=True, text=True).stdout
    return _flatten(yaml.safe_load(text))


def _call(ros, srv_type, name, request, timeout=30.0):
    client = ros.node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f"{name} not available"
    future = client.call_async(request)
    assert ros.spin_until(future.done, timeout), f"{name}: no answer"
    return future.result()


def _value(v: ParameterValue):
    return {ParameterType.PARAMETER_BOOL: v.bool_value, ParameterType.PARAMETER_INTEGER: v.integer_value,
            ParameterType.PARAMETER_DOUBLE: v.double_value,
            ParameterType.PARAMETER_STRING: v.string_value}.get(v.type, None)


def _double(name, x):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=x))


def _get(ros, names):
    r = _call(ros, GetParameters, f"{FQ}/get_parameters", GetParameters.Request(names=names))
    return [_value(v) for v in r.values]


def test_every_configuration_value_is_a_readable_parameter(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    config = _config("-p", "real_time_factor:=4.0")
    r = _call(ros, ListParameters, f"{FQ}/list_parameters", ListParameters.Request())
    names = set(r.result.names)
    missing = set(config) - names
    assert not missing, f"configuration values not declared: {sorted(missing)}"
    assert {"preset", "real_time_factor", "use_sim_time"} <= names
    keys = sorted(config)
    values = _get(ros, keys)
    for k, v in zip(keys, values):
        assert v == config[k], (k, v, config[k])
    assert _get(ros, ["preset", "real_time_factor", "supports.lp_front.damping", "bearing.rollers",
                      "defect.present", "node.on_blow_up"]) == ["defect", 4.0, 655.0, 8, True, "reset"]


def test_live_and_read_only_parameters(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    st = states(ros)
    req = SetParameters.Request(parameters=[
        _double("real_time_factor", 6.0),                                  # live: accepted
        _double("node.real_time_factor", -1.0),                            # bad value: library rule
        _double("gravity", 1.0),                                           # read-only
        Parameter(name="real_time_factor",                                 # wrong type
                  value=ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="fast")),
        _double("no.such.thing", 1.0),                                     # undeclared
    ])
    r = _call(ros, SetParameters, f"{FQ}/set_parameters", req)
    res = [(x.successful, x.reason) for x in r.results]
    assert res[0][0], res[0]
    assert not res[1][0] and "node.real_time_factor" in res[1][1] and ">= 0" in res[1][1], res[1]
    assert res[2] == (False, "read-only while running: restart with -p gravity:=1.0"), res[2]
    assert not res[3][0], res[3]
    assert not res[4][0], res[4]
    # The alias and the dotted name agree, and the loop uses the new factor.
    seen = []
    assert ros.spin_until(lambda: seen.append(_get(ros, ["node.real_time_factor", "real_time_factor"])) or seen[-1] == [6.0, 6.0], 30), seen[-5:]
    assert _get(ros, ["gravity"]) == [9.8]
    latest_state(ros, st, lambda s: abs(s.real_time_factor - 6.0) < 1.5, timeout=60)
    # All or nothing.
    r = _call(ros, SetParametersAtomically, f"{FQ}/set_parameters_atomically",
              SetParametersAtomically.Request(parameters=[_double("real_time_factor", 3.0),
                                                          _double("gravity", 2.0)]))
    assert not r.result.successful and "read-only" in r.result.reason
    assert _get(ros, ["real_time_factor"]) == [6.0]


def test_dampers_as_parameters(ros):
    ros.start_rig("-p", "preset:=sfd", "-p", "real_time_factor:=4.0")
    st = states(ros)
    latest_state(ros, st, lambda s: s.sim_time_s > 0.2)
    on = Parameter(name="dampers.hp_front.enabled",
                   value=ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=True))
    r = _call(ros, SetParameters, f"{FQ}/set_parameters", SetParameters.Request(parameters=[on]))
    assert r.results[0].successful, r.results[0].reason
    latest_state(ros, st, lambda s: s.sfd_enabled[2] and not s.sfd_enabled[0])


def test_params_file_and_overrides(ros, tmp_path):
    f = tmp_path / "rig.yaml"
    f.write_text(
        "rotor_rig:\n"
        "  ros__parameters:\n"
        "    preset: sfd\n"
        "    real_time_factor: 4.0\n"
        "    supports:\n"
        "      lp_front: {damping: 900.0}\n"
        "    drive.initial_lp_speed: 300.0\n"
        "other_node:\n"
        "  ros__parameters:\n"
        "    gravity: 1.0\n")
    ros.start_rig("--params-file", str(f), "-p", "supports.lp_front.damping:=950.0")
    assert _get(ros, ["preset", "supports.lp_front.damping", "drive.initial_lp_speed", "gravity",
                      "bearing.rollers", "real_time_factor"]) == ["sfd", 950.0, 300.0, 9.8, 34, 4.0]
    st = states(ros)
    s = latest_state(ros, st, lambda s: s.sim_time_s > 0.1)
    assert s.lp_speed_rad_s == 300.0 and abs(s.speed_ratio - 1.3) < 1e-12


def test_a_bad_params_file_is_refused_with_the_reason(ros, tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("/**:\n  ros__parameters:\n    supports: {lp_front: {stiffness: -1.0}}\n")
    rig = ros.start_rig("--params-file", str(f), wait_ready=False)
    assert rig.finish() == 2
    assert any("supports.lp_front.stiffness" in line and "> 0" in line for line in rig.output()), rig.output()


def test_parameters_follow_the_scenarios_events(ros):
    # The scenario removes the defect at 0.5 s (not a command): the defect.*
    # parameters mirror the rig, not the start-up configuration.
    scenario = str(Path(__file__).resolve().parent / "data" / "short_scenario.yaml")
    assert _config("-p", f"scenario:={scenario}")["defect.present"] is True
    ros.start_rig("-p", f"scenario:={scenario}", "-p", "real_time_factor:=4.0")
    tr = truths(ros)
    latest_state(ros, tr, lambda t: t.sim_time_s > 0.6 and len(t.defects) == 0)
    deadline = time.monotonic() + 10.0
    while _get(ros, ["defect.present"]) != [False]:
        assert time.monotonic() < deadline, "defect.present still true after the scenario removed it"
        time.sleep(0.1)
