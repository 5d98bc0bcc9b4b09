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

# --- the README's pip-route block, as printed, in a fresh workspace
# The block is extracted from README.md so that the two cannot drift. Three
# substitutions make it run here: `~/rig_ws` is the temporary workspace, the
# clone of <this repository> is a link to this checkout, and the node line
# gets `--duration-s 3` and runs in a private network namespace (isolate.sh).
if [[ -n "${ROTOR_RIG_COLCON_WS:-}" ]]; then
  WS="$ROTOR_RIG_COLCON_WS"
  rm -rf "$WS/build" "$WS/install" "$WS/log" "$WS/src/rotor-rig"
else
  WS="$(mktemp -d "${TMPDIR:-/tmp}/rotor-rig-colcon.XXXXXX")"
  trap 'rm -rf "$WS"' EXIT
fi
# build/rotor_rig is the node's cargo target directory: the checkout's.
mkdir -p "$WS/build"
ln -s "$REPO/target" "$WS/build/rotor_rig"

block="$(awk '
  $0 == "```bash" { inside = 1; text = ""; next }
  inside && $0 == "```" { if (text ~ /^# the pip route\n/) { printf "%s", text; exit } inside = 0; next }
  inside { text = text $0 "\n" }
' "$REPO/README.md")"
[[ -n "$block" ]] || die "README.md has no bash block starting '# the pip route'"
node_line='install/rotor_rig/lib/rotor_rig/rotor_rig_node'
grep -q "^$node_line " <<<"$block" || die "the README's pip block does not start the installed node"
script="$(sed -e "s|~/rig_ws|$WS|g" \
  -e "s|git clone <this repository> rotor-rig|ln -s $REPO rotor-rig|" \
  -e "s|^$node_line \([^#]*\).*$|isolate $node_line --duration-s 3 \1 >$WS/node.out 2>\&1|" <<<"$block")"

log "the README's pip route in $WS"
# A fresh shell: nothing of this script's environment but HOME and a PATH
# with cargo on it.
cargo_bin="$(dirname "$(command -v cargo)")"
env -i HOME="$HOME" PATH="$cargo_bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin" \
  bash -c 'set -e; cd "$HOME"; source "$1"; eval "$2"' bash "$HERE/isolate.sh" "$script" \
  >"$WS/block.log" 2>&1 || { tail -n 30 "$WS/block.log" >&2; die "the README's pip route (log above)"; }
grep -q '^FINAL ' "$WS/node.out" || { cat "$WS/node.out" >&2; die "the installed node printed no FINAL line"; }
grep -q 'up: preset sfd' "$WS/node.out" || die "the installed node did not start on preset sfd"
log "the README's pip route: built, and the installed node ran ($(grep '^FINAL ' "$WS/node.out" | cut -d' ' -f2-4))"

cd "$WS"
packages="$(colcon list --names-only | sort | tr '\n' ' ')"
[[ "$packages" == "rotor_rig rotor_rig_msgs " ]] || die "colcon sees packages '$packages', expected 'rotor_rig rotor_rig_msgs'"

# --- where ROS looks
P="$WS/install/rotor_rig"
for f in lib/rotor_rig/rotor_rig_node share/rotor_rig/package.xml share/rotor_rig/launch/rotor_rig.launch.py \
         share/rotor_rig/config/defect.yaml share/rotor_rig/config/sfd.yaml \
         share/rotor_rig/config/scenarios/runup.yaml share/ament_index/resource_index/packages/rotor_rig; do
  [[ -e "$P/$f" ]] || die "install/rotor_rig/$f missing"
done
# Read the whole output first: `| grep -q` would close the pipe at the first
# match, and under pipefail the node's SIGPIPE would fail the check.
config="$("$P/lib/rotor_rig/rotor_rig_node" --print-config)" \
  || die "installed rotor_rig_node --print-config failed"
grep -q '^# preset defect' <<<"$config" \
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
