#!/usr/bin/env python3
"""A peer of the rig: subscribes to /rig/displacement (SensorDataQoS) and
prints the LP disc's orbit twice a second: its centre, its RMS radius about
that centre and its peak-to-peak, from the probes `lp_disc_x` and `lp_disc_y`
(m, channel-major blocks). Started by try-it.sh next to the node.

    source launch-scripts/env.sh && python launch-scripts/peer_orbit.py [--ns /rig] [--seconds 20]
"""

import argparse
import time

import numpy as np
import rclpy
from rclpy.qos import qos_profile_sensor_data
from rotor_rig_msgs.msg import SampleBlock


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ns", default="/rig")
    p.add_argument("--seconds", type=float, default=None, help="stop after this many seconds")
    args = p.parse_args()

    rclpy.init()
    node = rclpy.create_node("orbit_peer")
    window = {"x": [], "y": [], "last": time.monotonic(), "stamp": None}

    def on_block(b: SampleBlock) -> None:
        data = np.asarray(b.data).reshape(len(b.channel_names), b.samples_per_channel)
        names = list(b.channel_names)
        window["x"].append(data[names.index("lp_disc_x")])
        window["y"].append(data[names.index("lp_disc_y")])
        window["stamp"] = b.header.stamp
        if time.monotonic() - window["last"] >= 0.5:
            x, y = np.concatenate(window["x"]), np.concatenate(window["y"])
            cx, cy = x.mean(), y.mean()
            r = np.sqrt(np.mean((x - cx) ** 2 + (y - cy) ** 2))
            s = window["stamp"]
            print(f"t={s.sec + s.nanosec * 1e-9:.2f} LP orbit: centre ({cx * 1e6:+8.2f}, {cy * 1e6:+8.2f}) um, "
                  f"RMS radius {r * 1e6:7.2f} um, p-p x {np.ptp(x) * 1e6:7.2f} y {np.ptp(y) * 1e6:7.2f} um",
                  flush=True)
            window.update(x=[], y=[], last=time.monotonic())

    node.create_subscription(SampleBlock, f"{args.ns}/displacement", on_block, qos_profile_sensor_data)
    print(f"orbit_peer: listening on {args.ns}/displacement", flush=True)
    end = None if args.seconds is None else time.monotonic() + args.seconds
    try:
        while rclpy.ok() and (end is None or time.monotonic() < end):
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
