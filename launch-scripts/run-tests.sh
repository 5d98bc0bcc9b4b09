#!/usr/bin/env bash
# The whole test suite: the physics library and tool (cargo), then the rclpy
# tests of the ROS node (in a private network namespace; see tests/ros/run.sh),
# with the colcon build of the repository in between.
#
#   ./launch-scripts/run-tests.sh            # everything
#   ROTOR_RIG_SKIP_ROS=1 ./launch-scripts/run-tests.sh   # cargo tests only
#   ROTOR_RIG_SKIP_COLCON=1 ./launch-scripts/run-tests.sh   # without the colcon build check
#   ROTOR_RIG_SKIP_SLURM=1 ./launch-scripts/run-tests.sh    # without the Slurm sample (needs root,
#                                                            # slurm-wlm and munge)
set -euo pipefail
cd "$(dirname "$0")/.."

# Release: the sweep and spectrum tests simulate minutes of rig time.
# The crate graph first: it is the architecture (see ARCHITECTURE.md).
launch-scripts/check-crate-graph.sh
cargo test --release
# The patched RustDDS copy's own unit tests (its PATCH(rotor-rig) fixes are
# tested there; third_party/rustdds/README.md): not a member, so built on its
# own, in debug, with its own lockfile. Their participants announce themselves
# by multicast, so they run in a private network namespace, loopback only with
# a multicast route (launch-scripts/isolate.sh): none of it leaves the machine.
# Built first, outside it, where cargo can fetch.
rustdds_tests=(env CARGO_TARGET_DIR=target/third_party cargo test --locked
  --manifest-path third_party/rustdds/Cargo.toml --lib)
"${rustdds_tests[@]}" --no-run
source launch-scripts/isolate.sh
isolate sh -c 'ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && exec "$@"' \
  sh "${rustdds_tests[@]}"

# The Slurm sample of docs/CAMPAIGNS.md, as printed, on a single-node Slurm.
if [[ "${ROTOR_RIG_SKIP_SLURM:-0}" == 1 ]]; then
  echo "run-tests: Slurm sample skipped (ROTOR_RIG_SKIP_SLURM=1)"
else
  tests/slurm/run.sh
fi

if [[ "${ROTOR_RIG_SKIP_ROS:-0}" == 1 ]]; then
  echo "run-tests: ROS tests skipped (ROTOR_RIG_SKIP_ROS=1)"
  exit 0
fi
# The colcon route (a workspace holding this repository; shares target/, so
# the node is built once), then the rclpy suite on the same binary.
if [[ "${ROTOR_RIG_SKIP_COLCON:-0}" == 1 ]]; then
  echo "run-tests: colcon build check skipped (ROTOR_RIG_SKIP_COLCON=1)"
else
  launch-scripts/colcon-build-check.sh
fi
tests/ros/run.sh
