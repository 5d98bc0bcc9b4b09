"""ROS 2 launch file for the rotor_rig node (`ros2 launch` needs the launch
and launch_ros packages of a full Jazzy install).

Installed by colcon (package `rotor_rig`, see README "As a colcon package"):

    ros2 launch rotor_rig rotor_rig.launch.py
    ros2 launch rotor_rig rotor_rig.launch.py preset:=sfd real_time_factor:=0.0

From a cargo checkout (the node in <repo>/target/release):

    cargo build --release --bin rotor_rig_node
    ros2 launch crates/node/launch/rotor_rig.launch.py params_file:=/path/rig.yaml namespace:=/bench2
    ros2 launch crates/node/launch/rotor_rig.launch.py extra_params:="drive.initial_lp_speed:=600.0 defect.present:=false"

The node is started with ExecuteProcess and the same `--ros-args` that
rclcpp nodes take. Peers that use the rig's messages need rotor_rig_msgs
(built by the same colcon build, or by launch-scripts/build-msgs.sh).

Arguments (all optional):
  binary         path to rotor_rig_node (default: the installed one when this
                 file is in install/rotor_rig/share/rotor_rig/launch, else
                 <repo>/target/release/rotor_rig_node)
  namespace      node namespace (default /rig)
  node_name      node name (default rotor_rig)
  params_file    ROS 2 params file (rotor_rig: ros__parameters: {...})
  preset         built-in preset (defect | sfd) or rig file to start from (default: the file's, else defect)
  real_time_factor  1 wall clock, N N-times faster, 0 as fast as possible
  extra_params   space-separated name:=value overrides, applied last
  log_level      debug | info | warn | error
"""

from pathlib import Path

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction
from launch.substitutions import LaunchConfiguration

PACKAGE = "rotor_rig"
EXECUTABLE = "rotor_rig_node"


def default_binary(launch_file: Path = Path(__file__)) -> str:
    """The node next to this launch file: <prefix>/lib/rotor_rig/rotor_rig_node
    when installed (<prefix>/share/rotor_rig/launch/this file), else the cargo
    build of the checkout (<repo>/crates/node/launch/this file)."""
    here = launch_file.resolve().parent
    if here.parent.name == PACKAGE and here.parent.parent.name == "share":
        return str(here.parents[2] / "lib" / PACKAGE / EXECUTABLE)
    return str(here.parents[2] / "target" / "release" / EXECUTABLE)


DEFAULT_BINARY = default_binary()

ARGUMENTS = {
    "binary": (DEFAULT_BINARY, "path to the rotor_rig_node executable"),
    "namespace": ("/rig", "node namespace"),
    "node_name": ("rotor_rig", "node name"),
    "params_file": ("", "ROS 2 params file (rotor_rig: ros__parameters: ...)"),
    "preset": ("", "built-in preset (defect or sfd) or rig file"),
    "real_time_factor": ("", "1 wall clock, N times faster, 0 as fast as possible"),
    "extra_params": ("", "space-separated name:=value parameter overrides"),
    "log_level": ("info", "debug, info, warn or error"),
}


def node_command(values: dict) -> list:
    """The command line for the given argument values (testable without launch)."""
    cmd = [values["binary"], "--ros-args",
           "-r", f"__ns:={values['namespace']}", "-r", f"__node:={values['node_name']}",
           "--log-level", values["log_level"]]
    if values["params_file"]:
        cmd += ["--params-file", values["params_file"]]
    for key in ("preset", "real_time_factor"):
        if values[key]:
            cmd += ["-p", f"{key}:={values[key]}"]
    for item in values["extra_params"].split():
        cmd += ["-p", item]
    return cmd


def _launch_node(context, *args, **kwargs):
    values = {k: LaunchConfiguration(k).perform(context) for k in ARGUMENTS}
    if not Path(values["binary"]).exists():
        raise RuntimeError(f"{values['binary']} not found: build it (`colcon build --cargo-args --release`, "
                           "or `cargo build --release --bin rotor_rig_node` in the checkout) "
                           "or pass binary:=/path/to/rotor_rig_node")
    return [ExecuteProcess(cmd=node_command(values), name=values["node_name"], output="screen",
                           sigterm_timeout="10")]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=d, description=text) for k, (d, text) in ARGUMENTS.items()]
        + [OpaqueFunction(function=_launch_node)])
