#!/usr/bin/env bash
# THE entry point of the rclpy test suite of the rotor_rig node.
#
#   tests/ros/run.sh                 # all tests, -q
#   tests/ros/run.sh -k spectra -x   # any pytest arguments
#
# 1. sets up the pip ROS 2 venv if needed (launch-scripts/setup-ros-venv.sh),
# 2. builds the node and the rotor-rig tool in release mode (debug is far too slow for real time),
# 3. enters a private network namespace (unshare -n or -rn: only loopback, so no
#    discovery traffic ever leaves the machine), brings lo up,
# 4. sources launch-scripts/env.sh and runs pytest on tests/ros.
#
# Needs root (unshare -n) or unprivileged user namespaces (unshare -rn);
# launch-scripts/isolate.sh says what to do when neither works. ROTOR_RIG_SKIP_BUILD=1 skips step 2 when the
# binaries exist; ROTOR_RIG_NODE=/path/to/rotor_rig_node (ROTOR_RIG_CLI=/path/to/rotor-rig) tests another build.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
VENV="${ROTOR_RIG_VENV:-$REPO/.venv}"

if [[ ! -x "$VENV/bin/python" ]] || ! "$VENV/bin/python" -c 'import rclpy, rotor_rig_msgs.msg, pytest, numpy' >/dev/null 2>&1; then
  ROTOR_RIG_VENV="$VENV" "$REPO/launch-scripts/setup-ros-venv.sh"
else
  # cheap and idempotent: rebuilds the messages only when msg/ changed
  ROTOR_RIG_VENV="$VENV" bash "$REPO/launch-scripts/build-msgs.sh" >/dev/null
fi

NODE="${ROTOR_RIG_NODE:-$REPO/target/release/rotor_rig_node}"
# The tool too: the tests read the topic table from `rotor-rig interface`.
CLI="${ROTOR_RIG_CLI:-$REPO/target/release/rotor-rig}"
if [[ "${ROTOR_RIG_SKIP_BUILD:-0}" != 1 || ! -x "$NODE" || ! -x "$CLI" ]]; then
  (cd "$REPO" && cargo build --release -p rotor_rig -p rotor-rig)
fi
export ROTOR_RIG_NODE="$NODE" ROTOR_RIG_CLI="$CLI"

# shellcheck source=../../launch-scripts/isolate.sh
source "$REPO/launch-scripts/isolate.sh"
HOW="$(isolate_method)" || { isolate true; exit 1; }
exec unshare "$HOW" -- bash -c '
  set -e
  ip link set lo up
  export ROTOR_RIG_VENV="$1"; shift
  source "$0/launch-scripts/env.sh"
  cd "$0"
  exec python -m pytest tests/ros -q -p no:cacheprovider "$@"
' "$REPO" "$VENV" "$@"
