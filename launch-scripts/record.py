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

The topics, their types and QoS come from the rig's topic table, as
`rotor-rig interface --json` prints it (launch-scripts/rig_interface.py
finds the built tool; without it, record says so and exits 2).

Stops after --duration seconds, or on Ctrl-C / SIGTERM; prints the counts.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import rig_interface  # noqa: E402  (beside this file)

# Not the rig's topic but ros2-client's log, recorded by default as well.
ROSOUT = {"name": "/rosout", "full_name": "/rosout", "type": "rcl_interfaces/msg/Log",
          "qos": {"reliability": "reliable", "durability": "transient_local", "history": "keep_last",
                  "depth": 10}}
DEFAULT_HELP = "every topic the node publishes (`rotor-rig interface`), and /rosout"


def known_topics(ns: str) -> list[dict]:
    """The rows of the rig's topic table (`rotor-rig interface --json`,
    names in `ns`), and /rosout."""
    return rig_interface.topics(namespace=ns) + [ROSOUT]


def default_topics(ns: str) -> list[str]:
    """What a recording holds without --topic: every topic the node
    publishes, and /rosout."""
    return [t["full_name"] for t in rig_interface.topics(namespace=ns, node="publisher")] + ["/rosout"]


def row_for(rows: list[dict], topic: str) -> dict | None:
    """The table's row of the full name `topic`: by full name, else by its
    last name (a remapped topic, `/other/state`)."""
    for t in rows:
        if t["full_name"] == topic:
            return t
    base = topic.rsplit("/", 1)[-1]
    return next((t for t in rows if t["name"].rsplit("/", 1)[-1] == base), None)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, type=Path, help="bag folder to create (must not exist)")
    p.add_argument("--ns", default="/rig", help="the node's namespace (default /rig)")
    p.add_argument("--topic", action="append", default=None,
                   help=f"topic to record, relative to --ns or absolute; repeatable (default: {DEFAULT_HELP})")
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


def qos_for(row: dict):
    """The recorder's subscription: the publisher's reliability and
    durability (a transient-local one gives its history to a late
    recorder), a deep queue."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    q = row["qos"]
    return QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                      reliability=(ReliabilityPolicy.BEST_EFFORT if q["reliability"] == "best_effort"
                                   else ReliabilityPolicy.RELIABLE),
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if q["durability"] == "transient_local"
                                  else DurabilityPolicy.VOLATILE))


def bag_qos(row: dict):
    """The QoS the publisher offers (the table's), for the bag's metadata."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    never = QosTime(sec=9223372036, nsec=854775807)
    q = row["qos"]
    return [Qos(history=QosHistory.KEEP_LAST, depth=q["depth"],
                reliability=(QosReliability.BEST_EFFORT if q["reliability"] == "best_effort"
                             else QosReliability.RELIABLE),
                durability=(QosDurability.TRANSIENT_LOCAL if q["durability"] == "transient_local"
                            else QosDurability.VOLATILE),
                deadline=never, lifespan=never, liveliness=QosLiveliness.AUTOMATIC,
                liveliness_lease_duration=never, avoid_ros_namespace_conventions=False)]


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    import importlib

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rosbags.rosbag2 import StoragePlugin, Writer

    try:
        rows = known_topics(args.ns)
        wanted = [resolve(args.ns, t) for t in args.topic] if args.topic else default_topics(args.ns)
    except rig_interface.InterfaceError as e:
        print(f"record: cannot read the rig's topic table: {e}", file=sys.stderr)
        return 2
    plan = []
    for topic in wanted:
        row = row_for(rows, topic)
        if row is None:
            known = ", ".join(t["full_name"] for t in rows)
            print(f"record: no known type for topic {topic!r} (known: {known})", file=sys.stderr)
            return 2
        plan.append((topic, row["type"], row))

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
        for topic, msgtype, row in plan:
            conn = writer.add_connection(topic, msgtype, typestore=store, offered_qos_profiles=bag_qos(row))
            pkg, _, name = msgtype.split("/")
            cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
            counts[topic] = 0

            def callback(data, conn=conn, topic=topic, is_clock=row["name"] == "/clock"):
                if is_clock and args.use_sim_time:
                    # builtin_interfaces/Time right after the 4-byte CDR header
                    sec = int.from_bytes(data[4:8], "little", signed=True)
                    nsec = int.from_bytes(data[8:12], "little")
                    sim_now[0] = sec * 1_000_000_000 + nsec
                stamp = sim_now[0] if args.use_sim_time else time.time_ns()
                writer.write(conn, stamp, bytes(data))
                counts[topic] += 1

            node.create_subscription(cls, topic, callback, qos_for(row), raw=True)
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
