#!/usr/bin/env python3
"""Record the rig's topics to a rosbag2 (MCAP) bag, for machines without
`ros2 bag` (pip-only ROS: rclpy + rosbags).

    source launch-scripts/env.sh
    python launch-scripts/record.py --out bag_rig --duration 10
    python launch-scripts/record.py --out bag_rig --ns /rig --topic /rig/state --topic /clock

The messages are stored as received (serialized CDR, no decoding), stamped
with their receive time (wall clock) as `ros2 bag record` does, or with the
latest /clock time with --use-sim-time. The bag is a normal rosbag2 folder
(metadata.yaml + .mcap): `ros2 bag info`, rosbags, Foxglove and the mcap
tools read it. The rotor_rig_msgs definitions are read from msg/ of this
repository (or --msg-dir), so the MCAP carries their schemas.

Stops after --duration seconds, or on Ctrl-C / SIGTERM; prints the counts.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

SENSOR_TOPICS = ("displacement", "acceleration", "keyphasor")
DEFAULT_TOPICS = ("displacement", "acceleration", "keyphasor", "state", "/diagnostics", "/clock", "/rosout")
TYPES = {
    "displacement": "rotor_rig_msgs/msg/SampleBlock",
    "acceleration": "rotor_rig_msgs/msg/SampleBlock",
    "keyphasor": "rotor_rig_msgs/msg/SampleBlock",
    "state": "rotor_rig_msgs/msg/RigState",
    "speed_command": "rotor_rig_msgs/msg/SpeedCommand",
    "sfd_enable": "rotor_rig_msgs/msg/SfdEnable",
    "defect_command": "rotor_rig_msgs/msg/DefectCommand",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/clock": "rosgraph_msgs/msg/Clock",
    "/rosout": "rcl_interfaces/msg/Log",
}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, type=Path, help="bag folder to create (must not exist)")
    p.add_argument("--ns", default="/rig", help="the node's namespace (default /rig)")
    p.add_argument("--topic", action="append", default=None,
                   help="topic to record, relative to --ns or absolute; repeatable "
                        f"(default: {' '.join(DEFAULT_TOPICS)})")
    p.add_argument("--duration", type=float, default=None, help="stop after this many seconds")
    p.add_argument("--use-sim-time", action="store_true", help="stamp with the latest /clock time")
    p.add_argument("--msg-dir", type=Path, default=REPO / "msg" / "msg", help="rotor_rig_msgs .msg files")
    p.add_argument("--quiet", action="store_true")
    return p.parse_args(argv)


def resolve(ns: str, topic: str) -> str:
    return topic if topic.startswith("/") else f"{ns.rstrip('/')}/{topic}"


def name_as_rosbag2(bag: Path) -> None:
    """One naming scheme for every bag of the project: rosbag2's
    `<folder>/<folder>_0.mcap`, as `ros2 bag record` and `rotor-rig record`
    name it (rosbags writes `<folder>/<folder>.mcap`)."""
    import yaml

    old, new = bag / f"{bag.name}.mcap", bag / f"{bag.name}_0.mcap"
    if not old.exists():
        return
    old.rename(new)
    meta_path = bag / "metadata.yaml"
    meta = yaml.safe_load(meta_path.read_text())
    info = meta["rosbag2_bagfile_information"]
    info["relative_file_paths"] = [new.name if p == old.name else p for p in info["relative_file_paths"]]
    for f in info.get("files", []):
        if f.get("path") == old.name:
            f["path"] = new.name
    meta_path.write_text(yaml.safe_dump(meta, sort_keys=False))


def typestore_with_rig_msgs(msg_dir: Path):
    from rosbags.typesys import Stores, get_typestore, get_types_from_msg
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in sorted(msg_dir.glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), f"rotor_rig_msgs/msg/{f.stem}"))
    store.register(types)
    return store


def qos_for(topic_key: str):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    if topic_key in SENSOR_TOPICS:
        return QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST)
    if topic_key == "/rosout":
        return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL, history=HistoryPolicy.KEEP_LAST)
    return QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)


def bag_qos(topic_key: str):
    """The QoS the publisher offers, for the bag's metadata."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    never = QosTime(sec=9223372036, nsec=854775807)
    best_effort = topic_key in SENSOR_TOPICS
    return [Qos(history=QosHistory.KEEP_LAST, depth=10 if best_effort else (1 if topic_key == "/clock" else 10),
                reliability=QosReliability.BEST_EFFORT if best_effort else QosReliability.RELIABLE,
                durability=QosDurability.TRANSIENT_LOCAL if topic_key == "/rosout" else QosDurability.VOLATILE,
                deadline=never, lifespan=never, liveliness=QosLiveliness.AUTOMATIC,
                liveliness_lease_duration=never, avoid_ros_namespace_conventions=False)]


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    import importlib

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rosbags.rosbag2 import StoragePlugin, Writer

    keys = args.topic or list(DEFAULT_TOPICS)
    plan = []
    for key in keys:
        base = key.rsplit("/", 1)[-1]
        if key in TYPES:
            type_key = key
        elif base in TYPES:
            type_key = base
        elif f"/{base}" in TYPES:
            type_key = f"/{base}"
        else:
            print(f"record: no known type for topic {key!r} (known: {', '.join(TYPES)})", file=sys.stderr)
            return 2
        plan.append((resolve(args.ns, key), TYPES[type_key], type_key))

    store = typestore_with_rig_msgs(args.msg_dir)
    writer = Writer(args.out, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    rclpy.init()
    node = rclpy.create_node("rotor_rig_recorder")
    counts = {}
    sim_now = [0]
    stop = [False]

    def on_signal(*_):
        stop[0] = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        for topic, msgtype, type_key in plan:
            conn = writer.add_connection(topic, msgtype, typestore=store, offered_qos_profiles=bag_qos(type_key))
            pkg, _, name = msgtype.split("/")
            cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
            counts[topic] = 0

            def callback(data, conn=conn, topic=topic, type_key=type_key):
                if type_key == "/clock" and args.use_sim_time:
                    # builtin_interfaces/Time right after the 4-byte CDR header
                    sec = int.from_bytes(data[4:8], "little", signed=True)
                    nsec = int.from_bytes(data[8:12], "little")
                    sim_now[0] = sec * 1_000_000_000 + nsec
                stamp = sim_now[0] if args.use_sim_time else time.time_ns()
                writer.write(conn, stamp, bytes(data))
                counts[topic] += 1

            node.create_subscription(cls, topic, callback, qos_for(type_key), raw=True)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        t_end = None if args.duration is None else time.monotonic() + args.duration
        if not args.quiet:
            print(f"record: {args.out} <- {', '.join(t for t, _, _ in plan)}", flush=True)
        while not stop[0] and (t_end is None or time.monotonic() < t_end):
            executor.spin_once(timeout_sec=0.1)
    finally:
        writer.close()
        name_as_rosbag2(args.out)
        node.destroy_node()
        rclpy.try_shutdown()
    if not args.quiet:
        for topic, n in counts.items():
            print(f"record: {topic}: {n} messages")
    return 0


if __name__ == "__main__":
    sys.exit(main())
