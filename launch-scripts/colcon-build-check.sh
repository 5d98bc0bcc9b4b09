#!/usr/bin/env bash
# The colcon route, checked as a Jazzy user takes it: a fresh workspace whose
# src/ holds this repository, `colcon build` (colcon-ros-cargo), then the
# installed node, launch file, configurations and messages are where ROS
# tools look for them.
#
#   launch-scripts/colcon-build-check.sh            # temporary workspace, removed afterwards
#   ROTOR_RIG_COLCON_WS=/tmp/ws launch-scripts/colcon-build-check.sh   # keep it there
#
# The underlay is the project's pip ROS 2 venv (launch-scripts/setup-ros-venv.sh,
# which installs colcon, colcon-ros-cargo, colcon-cargo and cargo-ament-build). The node's cargo target
# directory is shared with the checkout (build/rotor_rig -> <repo>/target), so
# a node already built with `cargo build --release` is not built again.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
VENV="${ROTOR_RIG_VENV:-$REPO/.venv}"
CARGO_AMENT_BUILD_VERSION=0.1.11

log() { echo "colcon-build-check: $*"; }
die() { echo "colcon-build-check: FAILED: $*" >&2; exit 1; }

# --- the tools: colcon and cargo-ament-build in the venv (colcon-ros-cargo
# pulls a wheel of it); `cargo install` it where that wheel is missing.
if [[ ! -x "$VENV/bin/colcon" ]]; then
  ROTOR_RIG_VENV="$VENV" "$HERE/setup-ros-venv.sh"
fi
# shellcheck source=env.sh
ROTOR_RIG_VENV="$VENV" source "$HERE/env.sh"
if ! cargo ament-build --help >/dev/null 2>&1; then
  log "cargo install cargo-ament-build $CARGO_AMENT_BUILD_VERSION"
  cargo install --locked --quiet cargo-ament-build --version "$CARGO_AMENT_BUILD_VERSION"
fi

# --- a fresh workspace holding the repository
if [[ -n "${ROTOR_RIG_COLCON_WS:-}" ]]; then
  WS="$ROTOR_RIG_COLCON_WS"
  rm -rf "$WS/build" "$WS/install" "$WS/log" "$WS/src/rotor-rig"
else
  WS="$(mktemp -d "${TMPDIR:-/tmp}/rotor-rig-colcon.XXXXXX")"
  trap 'rm -rf "$WS"' EXIT
fi
mkdir -p "$WS/src" "$WS/build"
ln -s "$REPO" "$WS/src/rotor-rig"
ln -s "$REPO/target" "$WS/build/rotor_rig"

cd "$WS"
packages="$(colcon list --names-only | sort | tr '\n' ' ')"
[[ "$packages" == "rotor_rig rotor_rig_msgs " ]] || die "colcon sees packages '$packages', expected 'rotor_rig rotor_rig_msgs'"

log "colcon build in $WS"
# The pip wheels are not a sourced /opt/ros underlay: tell CMake which Python
# (the venv's 3.11) the message package's extension is for.
colcon build --event-handlers console_direct- \
  --cargo-args --release \
  --cmake-args -DPython3_EXECUTABLE="$VENV/bin/python" -DPython3_FIND_VIRTUALENV=ONLY -DBUILD_TESTING=OFF \
  || die "colcon build (logs in $WS/log/latest_build)"

# --- where ROS looks
P="$WS/install/rotor_rig"
for f in lib/rotor_rig/rotor_rig_node share/rotor_rig/package.xml share/rotor_rig/launch/rotor_rig.launch.py \
         share/rotor_rig/config/defect.yaml share/rotor_rig/config/sfd.yaml \
         share/rotor_rig/config/scenarios/runup.yaml share/ament_index/resource_index/packages/rotor_rig; do
  [[ -e "$P/$f" ]] || die "install/rotor_rig/$f missing"
done
"$P/lib/rotor_rig/rotor_rig_node" --print-config | grep -q '^# preset defect' \
  || die "installed rotor_rig_node --print-config did not print the default preset"
log "installed: node, launch file, configurations and scenarios"

# After sourcing install/setup.bash: the messages import, `ros2 run`'s lookup
# (<prefix of rotor_rig>/lib/rotor_rig/rotor_rig_node) finds the node, and the
# installed launch file's default binary is that node.
bash -c '
  set -e
  source install/setup.bash
  python - <<"PYEOF"
import importlib.util, os, sys, types
from ament_index_python.packages import get_package_prefix, get_package_share_directory
from rclpy.serialization import deserialize_message, serialize_message
import rotor_rig_msgs.msg as m

assert "/install/rotor_rig_msgs/" in m.__file__, m.__file__
block = m.SampleBlock(sample_rate_hz=25600.0, channel_names=["x1"], unit="m", samples_per_channel=1, data=[1e-6])
assert deserialize_message(serialize_message(block), m.SampleBlock).data.tolist() == [1e-6]

node = os.path.join(get_package_prefix("rotor_rig"), "lib", "rotor_rig", "rotor_rig_node")
assert os.access(node, os.X_OK), node

# the launch packages are not on pip: stand-ins, enough to import the file
class Thing:
    def __init__(self, *args, **kwargs):
        pass
launch, actions, subs = (types.ModuleType(n) for n in ("launch", "launch.actions", "launch.substitutions"))
launch.LaunchDescription = actions.DeclareLaunchArgument = actions.ExecuteProcess = Thing
actions.OpaqueFunction = subs.LaunchConfiguration = Thing
sys.modules.update({"launch": launch, "launch.actions": actions, "launch.substitutions": subs})
path = os.path.join(get_package_share_directory("rotor_rig"), "launch", "rotor_rig.launch.py")
spec = importlib.util.spec_from_file_location("rotor_rig_launch", path)
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
assert os.path.realpath(mod.DEFAULT_BINARY) == os.path.realpath(node), (mod.DEFAULT_BINARY, node)
print("colcon-build-check: sourced install/setup.bash: rotor_rig_msgs imports; launch file and ros2 run find", node)
PYEOF
' || die "the sourced workspace"
log "OK"
