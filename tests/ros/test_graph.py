"""The node on the ROS graph as rclpy sees it: name, namespace, topics,
types, QoS, services; namespace remapping and the discovery environment."""

from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from rig_helpers import NS, NODE, rig_interface

# ros2-client's own topics beside the rig's table.
CLIENT_PUBLISHED = {
    "/rosout": "rcl_interfaces/msg/Log",
    "/parameter_events": "rcl_interfaces/msg/ParameterEvent",
}
# The rig's table (`rotor-rig interface --json`), by the node's side.
TABLE = rig_interface.topics(namespace=NS)
PUBLISHED = {t["full_name"]: t["type"] for t in TABLE if t["node"] == "publisher"}
SUBSCRIBED = {t["full_name"]: t["type"] for t in TABLE if t["node"] == "subscriber"}
PARAMETER_SERVICES = ["get_parameters", "set_parameters", "set_parameters_atomically", "list_parameters",
                      "describe_parameters", "get_parameter_types"]


def _by_node(ros, kind: str, name: str, ns: str) -> dict[str, list[str]]:
    getter = {"pub": ros.node.get_publisher_names_and_types_by_node,
              "sub": ros.node.get_subscriber_names_and_types_by_node,
              "srv": ros.node.get_service_names_and_types_by_node}[kind]
    try:
        return {t: list(types) for t, types in getter(name, ns)}
    except Exception:  # the node is not known yet
        return {}


def _has_all(have: dict[str, list[str]], want: dict[str, str]) -> bool:
    return all(ty in have.get(t, []) for t, ty in want.items())


def test_node_topics_types_and_services(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")
    assert ros.spin_until(lambda: (NODE, NS) in ros.node.get_node_names_and_namespaces(), 30), \
        ros.node.get_node_names_and_namespaces()
    want_pub = dict(PUBLISHED, **CLIENT_PUBLISHED)
    assert ros.spin_until(lambda: _has_all(_by_node(ros, "pub", NODE, NS), want_pub), 30), \
        _by_node(ros, "pub", NODE, NS)
    assert ros.spin_until(lambda: _has_all(_by_node(ros, "sub", NODE, NS), SUBSCRIBED), 30), \
        _by_node(ros, "sub", NODE, NS)
    # Every topic the node advertises is a row of the table (or
    # ros2-client's), with the table's type: nothing beside the table.
    for t, types in _by_node(ros, "pub", NODE, NS).items():
        assert t in want_pub and want_pub[t] in types, (t, types, sorted(want_pub))
    # ros2-client's own readers (/clock as builtin_interfaces/msg/Time) aside.
    for t, types in _by_node(ros, "sub", NODE, NS).items():
        if t != "/clock" and t not in CLIENT_PUBLISHED:
            assert t in SUBSCRIBED and SUBSCRIBED[t] in types, (t, types, sorted(SUBSCRIBED))
    want_srv = {f"/rig/rotor_rig/{s}" for s in PARAMETER_SERVICES}
    assert ros.spin_until(lambda: want_srv <= set(_by_node(ros, "srv", NODE, NS)), 30), \
        sorted(_by_node(ros, "srv", NODE, NS))
    # The graph-wide listing agrees.
    topics = dict(ros.node.get_topic_names_and_types())
    for t, ty in {**PUBLISHED, **CLIENT_PUBLISHED, **SUBSCRIBED}.items():
        assert ty in topics.get(t, []), (t, topics.get(t))
    # ros2-client's own /clock reader adds builtin_interfaces/msg/Time there.
    assert "rosgraph_msgs/msg/Clock" in topics.get("/clock", [])


def test_qos_as_discovered(ros):
    ros.start_rig("-p", "real_time_factor:=4.0")

    def infos(topic):
        return [i for i in ros.node.get_publishers_info_by_topic(topic) if i.node_name == NODE]

    reliability = {"best_effort": ReliabilityPolicy.BEST_EFFORT, "reliable": ReliabilityPolicy.RELIABLE}
    durability = {"volatile": DurabilityPolicy.VOLATILE, "transient_local": DurabilityPolicy.TRANSIENT_LOCAL}
    for row in TABLE:
        if row["node"] != "publisher":
            continue
        topic, qos = row["full_name"], row["qos"]
        assert ros.spin_until(lambda: infos(topic), 30), topic
        got = infos(topic)[0].qos_profile
        assert got.reliability == reliability[qos["reliability"]], (topic, got)
        assert got.durability == durability[qos["durability"]], (topic, got)
    for topic in SUBSCRIBED:
        # The reliable subscription peers match, and the best-effort reader
        # beside it that the node reads (docs/ROS.md, "Topics").
        assert ros.spin_until(lambda: len(
            [i for i in ros.node.get_subscriptions_info_by_topic(topic) if i.node_name == NODE]) == 2, 30), topic
        subs = [i for i in ros.node.get_subscriptions_info_by_topic(topic) if i.node_name == NODE]
        assert sorted(i.qos_profile.reliability for i in subs) == sorted(
            [ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT]), (topic, [i.qos_profile for i in subs])


def test_no_clock_on_the_wall_clock(ros):
    ros.start_rig()  # real_time_factor 1: wall-clock stamps, no /clock
    assert ros.spin_until(lambda: "/rig/state" in _by_node(ros, "pub", NODE, NS), 30)
    ros.spin_for(1.0)
    assert "/clock" not in _by_node(ros, "pub", NODE, NS)


def test_namespace_and_name_remapping(ros):
    ros.start_rig("-r", "__ns:=/other", "-r", "__node:=rig_b", "-r", "state:=/rig_b_state",
                  "-p", "real_time_factor:=4.0")
    assert ros.spin_until(lambda: ("rig_b", "/other") in ros.node.get_node_names_and_namespaces(), 30), \
        ros.node.get_node_names_and_namespaces()
    want = {"/other/displacement": "rotor_rig_msgs/msg/SampleBlock",
            "/other/acceleration": "rotor_rig_msgs/msg/SampleBlock",
            "/rig_b_state": "rotor_rig_msgs/msg/RigState"}
    assert ros.spin_until(lambda: _has_all(_by_node(ros, "pub", "rig_b", "/other"), want), 30), \
        _by_node(ros, "pub", "rig_b", "/other")
    assert ros.spin_until(
        lambda: "/other/speed_command" in _by_node(ros, "sub", "rig_b", "/other"), 30)
    assert ros.spin_until(
        lambda: "/other/rig_b/set_parameters" in _by_node(ros, "srv", "rig_b", "/other"), 30)


def test_domain_id_is_honoured(ros):
    # The node on another domain than the test's context stays invisible...
    ros.start_rig("-p", "real_time_factor:=4.0", env={"ROS_DOMAIN_ID": str((ros.domain + 50) % 230)})
    ros.spin_for(5.0)
    assert (NODE, NS) not in ros.node.get_node_names_and_namespaces()
    # ... and one on the same domain, with the localhost-only settings, is found.
    ros.start_rig("-r", "__node:=rig_local", "-p", "real_time_factor:=4.0",
                  env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_LOCALHOST_ONLY": "1"})
    assert ros.spin_until(lambda: ("rig_local", NS) in ros.node.get_node_names_and_namespaces(), 30), \
        ros.node.get_node_names_and_namespaces()


def test_discovery_range_off_is_invisible(ros):
    ros.start_rig("-p", "real_time_factor:=4.0", env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"})
    ros.spin_for(5.0)
    assert (NODE, NS) not in ros.node.get_node_names_and_namespaces()


def test_bad_environment_and_arguments_are_refused(ros):
    rig = ros.start_rig("-p", "real_time_factor:=4.0", env={"ROS_DOMAIN_ID": "999"}, wait_ready=False)
    assert rig.finish() == 2
    assert any("ROS_DOMAIN_ID=999" in line for line in rig.output()), rig.output()
    rig = ros.start_rig("-p", "gravity:=-1.0", wait_ready=False)
    assert rig.finish() == 2
    assert any("gravity" in line and ">= 0" in line for line in rig.output()), rig.output()
    rig = ros.start_rig("--frobnicate", wait_ready=False)
    assert rig.finish() == 2
    assert any("frobnicate" in line for line in rig.output()), rig.output()
