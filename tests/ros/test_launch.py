"""launch-scripts: the launch file's command line starts the node (with
stand-ins for the launch packages when they are not installed), and
run-node.sh starts the default rig."""

import importlib.util
import subprocess
import sys
import types

from conftest import NODE_BINARY, REPO
from rig_helpers import NS, NODE


def _load_launch_file():
    if "launch" not in sys.modules and importlib.util.find_spec("launch") is None:
        # pip-only ROS has no launch package: minimal stand-ins, enough to
        # import the file and build its description.
        launch = types.ModuleType("launch")
        actions = types.ModuleType("launch.actions")
        subs = types.ModuleType("launch.substitutions")

        class _Thing:
            def __init__(self, *args, **kwargs):
                self.args, self.kwargs = args, kwargs

        launch.LaunchDescription = _Thing
        actions.DeclareLaunchArgument = actions.ExecuteProcess = actions.OpaqueFunction = _Thing
        subs.LaunchConfiguration = _Thing
        launch.actions, launch.substitutions = actions, subs
        sys.modules.update({"launch": launch, "launch.actions": actions, "launch.substitutions": subs})
    spec = importlib.util.spec_from_file_location("rotor_rig_launch", REPO / "crates" / "node" / "launch" / "rotor_rig.launch.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_launch_file_command_starts_the_node(ros):
    mod = _load_launch_file()
    assert mod.generate_launch_description() is not None
    values = {k: d for k, (d, _) in mod.ARGUMENTS.items()}
    values.update(binary=str(NODE_BINARY), namespace="/launched", preset="sfd", real_time_factor="4.0",
                  extra_params="drive.initial_lp_speed:=300.0 defect.present:=false")
    cmd = mod.node_command(values)
    assert cmd[:2] == [str(NODE_BINARY), "--ros-args"]
    rig = ros.start_rig(*cmd[2:])
    assert ros.spin_until(lambda: (NODE, "/launched") in ros.node.get_node_names_and_namespaces(), 30)
    assert rig.alive()


def test_run_node_script_starts_the_default_rig(ros):
    from conftest import RigProcess
    proc = RigProcess(["bash", str(REPO / "launch-scripts" / "run-node.sh"), "--duration-s", "30"],
                      ros.env({"ROTOR_RIG_SKIP_BUILD": "1"}))
    ros.rigs.append(proc)
    assert proc.wait_line(lambda l: l.startswith("READY /rig/rotor_rig"), timeout=300), proc.output()[-20:]
    assert ros.spin_until(lambda: (NODE, NS) in ros.node.get_node_names_and_namespaces(), 30)
    line = proc.wait_line(lambda l: "preset defect, defect present" in l, timeout=10)
    assert line and "SFDs [false, false, false]" in line and "LP 700 rad/s" in line, line


def test_launch_file_finds_the_installed_node_and_the_checkout_build():
    from pathlib import Path
    mod = _load_launch_file()
    installed = Path("/ws/install/rotor_rig/share/rotor_rig/launch/rotor_rig.launch.py")
    assert mod.default_binary(installed) == "/ws/install/rotor_rig/lib/rotor_rig/rotor_rig_node"
    checkout = REPO / "crates" / "node" / "launch" / "rotor_rig.launch.py"
    assert mod.default_binary(checkout) == str(REPO.resolve() / "target" / "release" / "rotor_rig_node")
