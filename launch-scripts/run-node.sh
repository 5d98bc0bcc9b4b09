#!/usr/bin/env bash
# Build the rotor_rig node (release) and run it on the default configuration:
# node /rig/rotor_rig, preset `defect` with the defect present, the SFD
# paper's three dampers available and off, holding 700 rad/s until
# commanded, paced to the wall clock. A status line every 5 s.
#
#   launch-scripts/run-node.sh                                   # the default rig
#   launch-scripts/run-node.sh --ros-args -p preset:=sfd -p real_time_factor:=0.0
#   launch-scripts/run-node.sh --ros-args --params-file my_rig.yaml -r __ns:=/bench2
#   launch-scripts/run-node.sh --isolated --duration-s 20        # in a private network namespace
#
# Every argument goes to rotor_rig_node (see `rotor_rig_node --help` and
# docs/ROS.md), except --isolated, which runs the node in a private network
# namespace (loopback only; `unshare -n` as root, else `unshare -rn`, see
# isolate.sh): nothing is discovered outside, which is what
# you want on a shared machine or in CI; start your rclpy peers in the same
# namespace then. The ROS environment (ROS_DOMAIN_ID,
# ROS_AUTOMATIC_DISCOVERY_RANGE, ROS_LOCALHOST_ONLY) is honoured.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/.." && pwd)"

isolated=0
args=()
for a in "$@"; do
  if [[ "$a" == "--isolated" ]]; then isolated=1; else args+=("$a"); fi
done

NODE="$REPO/target/release/rotor_rig_node"
# ROTOR_RIG_SKIP_BUILD=1: use the existing binary (tests, CI after its build).
if [[ "${ROTOR_RIG_SKIP_BUILD:-0}" != 1 || ! -x "$NODE" ]]; then
  (cd "$REPO" && cargo build --release -p rotor_rig >&2)
fi
# ros2-client warns without ROS_DISTRO; the venv (if any) is not needed by the node.
export ROS_DISTRO="${ROS_DISTRO:-jazzy}"

if [[ "$isolated" == 1 ]]; then
  # shellcheck source=isolate.sh
  source "$HERE/isolate.sh"
  isolate "$NODE" ${args[@]+"${args[@]}"}
  exit $?
fi
exec "$NODE" ${args[@]+"${args[@]}"}
