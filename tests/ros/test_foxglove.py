"""The node's Foxglove endpoint (foxglove.sdk.v1 on 127.0.0.1:8765 by
default) against the node's own DDS graph: every topic it publishes is a
channel with a ros2msg schema, messages decode from that schema alone and are
the very CDR bytes of DDS, a client's SpeedCommand moves the rig, parameters
read and set through the protocol, and a client that never reads slows
nothing."""

from __future__ import annotations

import base64
import json
import os
import re
import socket
import struct
import subprocess
import time
from pathlib import Path

from rclpy._rclpy_pybind11 import NodeNameNonExistentError
from rosbags.rosbag2 import Reader
from rclpy.serialization import deserialize_message

from rotor_rig_msgs.msg import RigState

from foxglove_client import SUBPROTOCOL, FoxgloveClient
from rig_helpers import NODE, NS, RELIABLE10, blocks, contiguous_runs, latest_state, rig_interface, stamp_ns, states
from ros2msg_cdr import Schema

REPO = Path(__file__).resolve().parents[2]
MSG_DIR = REPO / "msg" / "msg"
CLI = Path(os.environ.get("ROTOR_RIG_CLI", REPO / "target" / "release" / "rotor-rig"))


def _stripped(text: str) -> str:
    lines = (l.split("#", 1)[0].strip() for l in text.splitlines())
    return "".join(l + "\n" for l in lines if l)


def _topics_over_dds(ros) -> dict[str, str]:
    """The node's topics as the DDS graph shows them: topic -> type. The
    command topics it reads count too: they are advertised for their
    schemas, which tell a client how to write them."""
    found = {}

    def ok():
        found.clear()
        try:
            pubs = ros.node.get_publisher_names_and_types_by_node(NODE, NS)
            subs = ros.node.get_subscriber_names_and_types_by_node(NODE, NS)
        except NodeNameNonExistentError:  # not discovered yet
            return False
        for topic, types in pubs:
            found[topic] = types[0]
        for topic, types in subs:
            found.setdefault(topic, types[0])
        # Every topic of the rig's table, read and written: discovery brings
        # the node's readers and writers one by one, so a few present say
        # nothing about the rest.
        return all(t["full_name"] in found for t in rig_interface.topics(namespace=NS)) and "/rosout" in found

    assert ros.spin_until(ok, 30), found
    # ros2-client's own; its parameter events reach a Foxglove client as
    # the protocol's parameter values instead.
    found.pop("/parameter_events", None)
    return found


def test_every_topic_decodes_from_its_schema_and_a_client_command_moves_the_rig(ros):
    ros.start_rig("-p", "real_time_factor:=2.0")
    dds = _topics_over_dds(ros)
    fox = FoxgloveClient()  # the default address
    try:
        assert fox.pump(20, lambda: fox.server_info and len(fox.channels) >= len(dds)), fox.channels
        caps = set(fox.server_info["capabilities"])
        assert {"clientPublish", "parameters"} <= caps, caps
        advertised = {c["topic"]: c for c in fox.channels.values()}
        assert set(advertised) == set(dds), (sorted(advertised), sorted(dds))
        for topic, type_name in dds.items():
            c = advertised[topic]
            assert (c["encoding"], c["schemaEncoding"], c["schemaName"]) == ("cdr", "ros2msg", type_name), c
            pkg, _, short = type_name.split("/")
            own = MSG_DIR / f"{short}.msg"
            if pkg == "rotor_rig_msgs":
                # The .msg first, then a MSG: block for every type it uses.
                assert c["schema"].startswith(_stripped(own.read_text())), topic
            Schema(type_name, c["schema"])  # every nested type is defined
        assert "MSG: std_msgs/Header" in advertised[f"{NS}/state"]["schema"]
        _layout_uses_only(advertised)

        # Decoded from the schema alone, and byte for byte what DDS carries.
        raw_states = []
        ros.node.create_subscription(RigState, f"{NS}/state", raw_states.append, RELIABLE10, raw=True)
        fox.subscribe(f"{NS}/displacement", f"{NS}/state")
        assert fox.pump(30, lambda: len(fox.messages) == 2 and all(len(v) >= 5 for v in fox.messages.values()))
        block = fox.decoded(f"{NS}/displacement")[-1]
        assert block["sample_rate_hz"] == 25600.0 and block["unit"] == "m"
        assert len(block["data"]) == block["samples_per_channel"] * len(block["channel_names"])
        assert block["channel_names"][:2] == ["lp_disc_x", "lp_disc_y"]
        state = fox.decoded(f"{NS}/state")[-1]
        assert abs(state["lp_speed_rad_s"] - 700.0) < 1e-6, state["lp_speed_rad_s"]
        assert state["support_names"] == ["lp_front", "lp_rear", "hp_front"]
        assert ros.spin_until(lambda: len(raw_states) >= 20, 30)
        fox_bytes = set(fox.raw(f"{NS}/state"))
        same = [b for b in raw_states if b in fox_bytes]
        assert same, "no state message with the same bytes on both endpoints"
        # The schema-only decoder reads them as rclpy's generated code does.
        ours = Schema("rotor_rig_msgs/msg/RigState", advertised[f"{NS}/state"]["schema"])
        mine, theirs = ours.decode(same[-1]), deserialize_message(same[-1], RigState)
        for field in ("sim_time_s", "lp_speed_rad_s", "lp_freq_hz", "support_names", "overruns"):
            assert mine[field] == (list(getattr(theirs, field)) if field == "support_names" else getattr(theirs, field)), field
        assert mine["header"]["stamp"]["nanosec"] == theirs.header.stamp.nanosec

        # A client's SpeedCommand goes through the node's one validation.
        command_schema = Schema("rotor_rig_msgs/msg/SpeedCommand", (MSG_DIR / "SpeedCommand.msg").read_text())
        ch = fox.advertise(f"{NS}/speed_command", "rotor_rig_msgs/msg/SpeedCommand")
        time.sleep(0.2)
        cmd = {"target_lp_speed_rad_s": 500.0, "ramp_rate_rad_s2": 400.0, "speed_ratio": 0.0}
        fox.publish(ch, command_schema.encode(cmd))
        st = states(ros)
        latest_state(ros, st, lambda s: s.target_lp_speed_rad_s == 500.0 and abs(s.lp_speed_rad_s - 500.0) < 1.0)
        # One the rig refuses (beyond drive.max_lp_speed) changes nothing.
        fox.publish(ch, command_schema.encode(dict(cmd, target_lp_speed_rad_s=1e9)))
        assert ros.spin_until(lambda: st.last() is not None and st.last().refused_commands >= 1, 30)
        assert st.last().target_lp_speed_rad_s == 500.0

        # Parameters: read from the node's store, set through its owner.
        got = fox.get_parameters(["node.status_period_s", "bearing.rollers"])
        assert got["node.status_period_s"] == 5.0 and got["bearing.rollers"] == 8, got
        assert fox.set_parameters({"node.status_period_s": 2.0}) == {"node.status_period_s": 2.0}
        # A read-only one stays, with the node's reason as a status.
        assert fox.set_parameters({"bearing.rollers": 9}) == {"bearing.rollers": 8}
        assert fox.pump(5, lambda: any("read-only while running" in s["message"] for s in fox.statuses))
        # A damper switch is the same command as sfd_enable; a client
        # subscribed to it is sent the change unasked.
        fox.subscribe_parameters(["dampers.lp_front.enabled"])
        time.sleep(0.2)
        assert fox.set_parameters({"dampers.lp_front.enabled": True}) == {"dampers.lp_front.enabled": True}
        latest_state(ros, st, lambda s: list(s.sfd_enabled) == [True, False, False])
        assert fox.pushed_parameters("dampers.lp_front.enabled") is True
    finally:
        fox.close()


def _layout_uses_only(advertised: dict) -> None:
    """Every topic and field the shipped Foxglove layout names exists."""
    layout = json.loads((REPO / "foxglove" / "rotor_rig_layout.json").read_text())
    text = json.dumps(layout["configById"])
    paths = set(re.findall(r'"(/(?:rig/\w+|diagnostics|rosout)(?:\.[\w\[\]:.]+)?)"', text))
    assert paths, "the layout names no topic"
    for p in paths:
        topic, _, field = p.partition(".")
        assert topic in advertised, p
        if field:
            c = advertised[topic]
            name = field.split("[")[0].split(".")[0]
            schema = Schema(c["schemaName"], c["schema"])
            fields = [f for f, _, _ in schema.types[schema.root]]
            assert name in fields, (p, fields)
    for script in layout["userNodes"].values():
        for topic in re.findall(r'"(/rig/\w+)"', script["sourceCode"]):
            assert topic in advertised, topic


def _stalled_client(port: int) -> socket.socket:
    """A WebSocket client that subscribes to every channel, then never
    reads: a tiny receive buffer, no recv() after the handshake."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    key = base64.b64encode(b"0123456789abcdef").decode()
    s.sendall((f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
               f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
               f"Sec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        head += s.recv(1)
    assert b" 101 " in head.split(b"\r\n")[0], head
    subs = [{"id": i, "channelId": i} for i in range(1, 40)]
    payload = json.dumps({"op": "subscribe", "subscriptions": subs}).encode()
    mask = b"\x01\x02\x03\x04"
    frame = bytes([0x81, 0xFE]) + struct.pack(">H", len(payload)) + mask
    frame += bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
    s.sendall(frame)
    return s


def test_a_client_that_never_reads_slows_neither_the_rig_nor_dds(ros):
    port = 8790
    rig = ros.start_rig("-p", f"foxglove.port:={port}")  # real time, on the wall clock
    reader = FoxgloveClient(f"ws://127.0.0.1:{port}")
    stalled = _stalled_client(port)
    try:
        assert reader.pump(20, lambda: len(reader.channels) >= 6)
        reader.subscribe(f"{NS}/displacement", f"{NS}/acceleration", f"{NS}/state")
        disp = blocks(ros)
        st = states(ros)
        t0 = time.monotonic()
        ros.spin_for(15.0)
        wall = time.monotonic() - t0
        # DDS: one contiguous run of blocks (a blocked node would open a gap).
        runs = contiguous_runs(disp.msgs[2:])
        assert len(runs) == 1, [len(r) for r in runs]
        # The rig kept going: 15 s of wall time is 15 s of simulated time at
        # real time; a node held by the stalled socket would stand still.
        sim = st.msgs[-1].sim_time_s - st.msgs[0].sim_time_s
        print(f"stalled client: {wall:.1f} s wall, {sim:.2f} s simulated, {len(disp.msgs)} blocks on DDS, "
              f"{len(reader.messages.get(reader.channel(f'{NS}/displacement'), []))} to the reading client")
        assert sim > 0.5 * wall, (sim, wall)
        # The reading client got its share.
        assert len(reader.decoded(f"{NS}/state")) > 0.5 * wall * 20
    finally:
        stalled.close()
        reader.close()
    assert rig.alive()


def test_play_serves_a_recorded_bag_with_its_schemas_and_bytes(tmp_path, ros):
    scenario = tmp_path / "s.yaml"
    scenario.write_text("description: foxglove play\nduration: 3.0\n")
    bag = tmp_path / "bag"
    rec = subprocess.run([str(CLI), "record", "--scenario", str(scenario), "--out", str(bag), "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert rec.returncode == 0, rec.stderr
    recorded, schemas = {}, {}
    with Reader(bag) as reader:
        for conn, _t, raw in reader.messages():
            recorded.setdefault(conn.topic, set()).add(bytes(raw))
            schemas[conn.topic] = conn.msgtype
    port = 8793
    player = subprocess.Popen([str(CLI), "play", str(bag), "--rate", "0.5", "--foxglove-port", str(port)],
                              env=ros.env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        fox = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout=30)
        assert fox.pump(10, lambda: len(fox.channels) >= len(recorded))
        for c in fox.channels.values():
            if c["topic"] in schemas:
                assert c["schemaName"] == schemas[c["topic"]], c["topic"]
        fox.subscribe(f"{NS}/state", f"{NS}/displacement")
        assert fox.pump(20, lambda: all(len(v) >= 10 for v in fox.messages.values()) and len(fox.messages) == 2)
        for topic in (f"{NS}/state", f"{NS}/displacement"):
            got = fox.raw(topic)
            assert set(got) <= recorded[topic], topic  # the recorded bytes, as recorded
        fox.close()
    finally:
        player.wait(60)
    assert player.returncode == 0, player.stderr.read()
