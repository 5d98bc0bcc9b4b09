"""The rig's topic table for the Python side, read from the built tool:
`rotor-rig interface --json` prints the Rust table
(`rotor_session::interface::Topic::ALL`, its sensor sets' channels for one
rig), so that record.py and the rclpy tests keep no list of their own
(docs/ROS.md, "The interface table").

The tool is `$ROTOR_RIG_CLI`, else `target/release/rotor-rig` of this
repository, else `rotor-rig` on the PATH (a colcon or cargo install).
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


class InterfaceError(RuntimeError):
    """The table cannot be read (no tool, or the tool refused the rig)."""


def cli_binary() -> Path:
    """The `rotor-rig` tool to ask; InterfaceError if there is none."""
    given = os.environ.get("ROTOR_RIG_CLI")
    if given:
        path = Path(given)
        if not path.is_file():
            raise InterfaceError(f"ROTOR_RIG_CLI={given}: no such file")
        return path
    built = REPO / "target" / "release" / "rotor-rig"
    if built.is_file():
        return built
    on_path = shutil.which("rotor-rig")
    if on_path:
        return Path(on_path)
    raise InterfaceError(
        f"the rotor-rig tool is missing ({built}, nor on the PATH): build it with "
        "`cargo build --release -p rotor-rig`, or set ROTOR_RIG_CLI=/path/to/rotor-rig")


@functools.lru_cache(maxsize=16)
def table(preset: str | None = None, namespace: str = "/rig") -> dict:
    """`rotor-rig interface --json` for `preset` (a preset name or a rig
    file; the tool's default without), its names in `namespace`."""
    cmd = [str(cli_binary()), "interface", "--json", "--namespace", namespace]
    if preset is not None:
        cmd += ["--preset", preset]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise InterfaceError(f"{' '.join(cmd)}: {r.stderr.strip() or f'exit status {r.returncode}'}")
    return json.loads(r.stdout)


def topics(preset: str | None = None, namespace: str = "/rig", *, node: str | None = None,
           writers: tuple[str, ...] | None = None) -> list[dict]:
    """The table's rows, in table order; `node`: only the node's
    `publisher` or `subscriber` topics; `writers`: only those written by
    these (`session`, `node`, `peer`)."""
    return [t for t in table(preset, namespace)["topics"]
            if (node is None or t["node"] == node) and (writers is None or t["writer"] in writers)]


def sensor_topics(preset: str | None = None, namespace: str = "/rig") -> list[dict]:
    """The rows that carry a sensor set's blocks."""
    return [t for t in table(preset, namespace)["topics"] if t["sensor_set"] is not None]


def channels(set_name: str, preset: str | None = None) -> list[str]:
    """The channels of sensor set `set_name` on the rig, in data order."""
    for t in sensor_topics(preset):
        if t["name"] == set_name:
            return list(t["sensor_set"]["channels"])
    raise InterfaceError(f"no sensor set {set_name!r} in the table")
