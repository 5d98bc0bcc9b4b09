"""The node's own parameter services: descriptors as `ros2 param describe`
shows them (read-only, ranges, descriptions), types, a set refused by the
rig's rules is answered unsuccessful with the reason (and changes nothing),
and calls that arrive together are all answered."""

import math

from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rcl_interfaces.srv import (DescribeParameters, GetParameters, GetParameterTypes, ListParameters,
                                SetParameters, SetParametersAtomically)

from rig_helpers import latest_state, states

FQ = "/rig/rotor_rig"


def _call(ros, srv_type, name, request, timeout=30.0):
    client = ros.node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f"{name} not available"
    future = client.call_async(request)
    assert ros.spin_until(future.done, timeout), f"{name}: no answer"
    return future.result()


def _double(name, x):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=x))


def _bool(name, b):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=b))


def _describe(ros, names):
    r = _call(ros, DescribeParameters, f"{FQ}/describe_parameters", DescribeParameters.Request(names=names))
    assert len(r.descriptors) == len(names)
    return {d.name: d for d in r.descriptors}


def test_describe_shows_read_only_ranges_and_descriptions(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    d = _describe(ros, ["real_time_factor", "node.real_time_factor", "node.status_period_s", "node.on_blow_up",
                        "dampers.hp_front.enabled", "gravity", "supports.lp_front.damping", "bearing.rollers",
                        "preset", "scenario", "use_sim_time", "node.tick_period_s"])
    # Live: settable, with the library's bounds as a floating point range.
    for name in ["real_time_factor", "node.real_time_factor"]:
        assert not d[name].read_only, name
        assert d[name].type == ParameterType.PARAMETER_DOUBLE
        (rng,) = d[name].floating_point_range
        assert (rng.from_value, rng.to_value, rng.step) == (0.0, 1000.0, 0.0), rng
        assert "wall clock" in d[name].description, d[name].description
    (rng,) = d["node.status_period_s"].floating_point_range
    assert (rng.from_value, rng.to_value) == (0.1, 86400.0)
    assert not d["node.on_blow_up"].read_only and d["node.on_blow_up"].type == ParameterType.PARAMETER_STRING
    assert "reset or hold" in d["node.on_blow_up"].additional_constraints
    assert not d["dampers.hp_front.enabled"].read_only
    assert d["dampers.hp_front.enabled"].type == ParameterType.PARAMETER_BOOL
    assert "any orbit" in d["dampers.hp_front.enabled"].additional_constraints
    # Everything else: read-only, described, no range unless it has one.
    for name in ["gravity", "supports.lp_front.damping", "bearing.rollers", "preset", "scenario", "use_sim_time",
                 "node.tick_period_s"]:
        assert d[name].read_only, name
        assert d[name].description, name
        assert not d[name].dynamic_typing, name
    assert d["bearing.rollers"].type == ParameterType.PARAMETER_INTEGER
    assert not d["gravity"].floating_point_range and not d["bearing.rollers"].integer_range
    assert "supports" in d["supports.lp_front.damping"].description
    assert d["node.tick_period_s"].floating_point_range[0].to_value == 1.0
    # An undeclared name is described as not set.
    u = _describe(ros, ["no.such.thing"])["no.such.thing"]
    assert u.type == ParameterType.PARAMETER_NOT_SET
    # Types agree with the descriptors.
    names = ["real_time_factor", "bearing.rollers", "node.on_blow_up", "dampers.hp_front.enabled", "no.such"]
    r = _call(ros, GetParameterTypes, f"{FQ}/get_parameter_types", GetParameterTypes.Request(names=names))
    assert list(r.types) == [ParameterType.PARAMETER_DOUBLE, ParameterType.PARAMETER_INTEGER,
                             ParameterType.PARAMETER_STRING, ParameterType.PARAMETER_BOOL,
                             ParameterType.PARAMETER_NOT_SET]


def test_a_set_out_of_range_or_read_only_is_refused_with_the_reason(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    r = _call(ros, SetParameters, f"{FQ}/set_parameters", SetParameters.Request(parameters=[
        _double("real_time_factor", 1001.0), _double("node.status_period_s", 0.01),
        _double("gravity", 1.0), _double("real_time_factor", math.nan), _double("node.status_period_s", 2.0)]))
    res = [(x.successful, x.reason) for x in r.results]
    assert not res[0][0] and "<= 1000" in res[0][1], res[0]
    assert not res[1][0] and ">= 0.1" in res[1][1], res[1]
    assert res[2] == (False, "read-only while running: restart with -p gravity:=1.0"), res[2]
    assert not res[3][0] and "finite" in res[3][1], res[3]
    assert res[4] == (True, ""), res[4]
    g = _call(ros, GetParameters, f"{FQ}/get_parameters",
              GetParameters.Request(names=["real_time_factor", "node.status_period_s", "gravity"]))
    assert [v.double_value for v in g.values] == [4.0, 2.0, 9.8]


def test_a_damper_set_at_the_resonance_is_answered_successful_and_takes_effect(ros):
    # Preset sfd at fL = 60 Hz, on its first resonance with the dampers off:
    # the journals orbit beyond the clearance. The parameters take the same
    # path as sfd_enable (PHYSICS.md 8.2: dampers switch at any orbit), so
    # the set succeeds, and a set answered successful has taken effect.
    ros.start_rig("-p", "preset:=sfd", "-p", f"drive.initial_lp_speed:={2 * math.pi * 60}",
                  "-p", "real_time_factor:=5.0")
    st = states(ros)
    before = latest_state(ros, st, lambda s: s.sim_time_s > 1.5)
    assert before.sfd_max_eccentricity[1] > 1.0, list(before.sfd_max_eccentricity)
    names = ["dampers.lp_front.enabled", "dampers.lp_rear.enabled", "dampers.hp_front.enabled"]
    r = _call(ros, SetParametersAtomically, f"{FQ}/set_parameters_atomically",
              SetParametersAtomically.Request(parameters=[_bool(n, True) for n in names]))
    assert r.result.successful, r.result.reason
    g = _call(ros, GetParameters, f"{FQ}/get_parameters", GetParameters.Request(names=names))
    assert [v.bool_value for v in g.values] == [True, True, True]
    s = latest_state(ros, st, lambda s: list(s.sfd_enabled) == [True, True, True])
    assert s.refused_commands == 0


def test_concurrent_calls_are_all_answered(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    services = [
        (GetParameters, "get_parameters", lambda i: GetParameters.Request(names=["real_time_factor", "gravity"])),
        (DescribeParameters, "describe_parameters", lambda i: DescribeParameters.Request(names=["gravity"])),
        (ListParameters, "list_parameters", lambda i: ListParameters.Request()),
        (GetParameterTypes, "get_parameter_types", lambda i: GetParameterTypes.Request(names=["gravity"])),
        (SetParameters, "set_parameters",
         lambda i: SetParameters.Request(parameters=[_double("node.status_period_s", 1.0 + i)])),
    ]
    # Several clients per service, every call sent before any answer. Each
    # client reads every reply of its service (one reply topic) and must
    # hold them all until it spins: deeper than the default 10.
    clients = []
    deep = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    for srv, name, make in services:
        for k in range(4):
            c = ros.node.create_client(srv, f"{FQ}/{name}", qos_profile=deep)
            assert c.wait_for_service(timeout_sec=30), name
            clients.append((name, c, make))
    futures = []
    for i in range(5):
        for j, (name, c, make) in enumerate(clients):
            futures.append((name, c.call_async(make(i * len(clients) + j))))
    assert ros.spin_until(lambda: all(f.done() for _, f in futures), 60), \
        f"{sum(not f.done() for _, f in futures)} of {len(futures)} calls unanswered"
    sets = [f.result() for name, f in futures if name == "set_parameters"]
    assert sets and all(r.results[0].successful for r in sets)
    for name, f in futures:
        r = f.result()
        if name == "get_parameters":
            assert r.values[1].double_value == 9.8
        elif name == "list_parameters":
            assert "gravity" in r.result.names
    # The value in force is one of those set, and reads back.
    g = _call(ros, GetParameters, f"{FQ}/get_parameters", GetParameters.Request(names=["node.status_period_s"]))
    asked = {1.0 + i for i in range(5 * len(clients))}
    assert g.values[0].double_value in asked
