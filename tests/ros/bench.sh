#!/usr/bin/env bash
# Benchmark: the node's real-time factor running free with every sensor
# publishing to a subscriber, against the bare library's, in the same run.
#
#   tests/ros/bench.sh                       # presets sfd and defect, 10 s simulated each
#   tests/ros/bench.sh --seconds 30 --preset defect
#   tests/ros/bench.sh --no-subscriber       # publish to nobody
#
# Builds the node in release mode, then runs tests/ros/bench_node.py inside a
# private network namespace (unshare -n, root). On a machine shared with
# other work the numbers move: run it when the machine is quiet.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
VENV="${ROTOR_RIG_VENV:-$REPO/.venv}"
[[ -x "$VENV/bin/python" ]] || ROTOR_RIG_VENV="$VENV" "$REPO/launch-scripts/setup-ros-venv.sh"
if [[ "${ROTOR_RIG_SKIP_BUILD:-0}" != 1 ]]; then
  (cd "$REPO" && cargo build --release -p rotor_rig)
fi
exec unshare -n -- bash -c '
  set -e
  ip link set lo up
  export ROTOR_RIG_VENV="$1"; shift
  source "$0/launch-scripts/env.sh"
  exec python "$0/tests/ros/bench_node.py" "$@"
' "$REPO" "$VENV" "$@"
