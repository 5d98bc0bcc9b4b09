#!/usr/bin/env bash
# One command to see the rig on a ROS 2 graph: the node (default rig) and a
# peer (rclpy) printing the LP disc's orbit, together in one private network
# namespace, so nothing leaves the machine. Ctrl-C stops both.
#
#   launch-scripts/try-it.sh                 # until Ctrl-C
#   launch-scripts/try-it.sh --seconds 20    # stop after 20 s
#   launch-scripts/try-it.sh --seconds 20 --ros-args -p drive.initial_lp_speed:=600.0
#
# Builds the node if needed (release) and sets up the pip ROS venv on first
# use (launch-scripts/setup-ros-venv.sh, about a minute). Isolation as in
# isolate.sh (root, or unprivileged user namespaces).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"
VENV="${ROTOR_RIG_VENV:-$REPO/.venv}"

seconds=""
if [[ "${1:-}" == "--seconds" ]]; then
  seconds="$2"
  shift 2
fi

[[ -x "$VENV/bin/python" ]] && "$VENV/bin/python" -c 'import rclpy, rotor_rig_msgs.msg' 2>/dev/null \
  || ROTOR_RIG_VENV="$VENV" "$HERE/setup-ros-venv.sh"
NODE="$REPO/target/release/rotor_rig_node"
[[ "${ROTOR_RIG_SKIP_BUILD:-0}" == 1 && -x "$NODE" ]] || (cd "$REPO" && cargo build --release -p rotor_rig)

# shellcheck source=isolate.sh
source "$HERE/isolate.sh"
isolate bash -c '
  repo="$1" venv="$2" seconds="$3"; shift 3
  export ROTOR_RIG_VENV="$venv"
  source "$repo/launch-scripts/env.sh"
  node_args=()
  [[ -n "$seconds" ]] && node_args=(--duration-s "$seconds")
  "$repo/target/release/rotor_rig_node" "${node_args[@]}" "$@" &
  node=$!
  trap "kill -INT $node 2>/dev/null; wait $node 2>/dev/null" EXIT INT TERM
  peer_args=()
  [[ -n "$seconds" ]] && peer_args=(--seconds "$seconds")
  python "$repo/launch-scripts/peer_orbit.py" "${peer_args[@]}"
' try-it "$REPO" "$VENV" "$seconds" "$@"
