#!/usr/bin/env bash
# The crate graph is the data flow; this check keeps it so. Every library
# crate of the rig compiles without a DDS stack, an async runtime, a plotting
# or a CLI crate, and the generic ROS 2 glue depends on no crate of the rig.
# Prints one line per crate and exits non-zero on the first violation.
set -euo pipefail
cd "$(dirname "$0")/.."

forbidden='^(rustdds|ros2-client|tokio|plotters|clap|indicatif|mio|futures) '
rig='^(rotor-model|rotor-measurement|rotor-analysis|rotor-scoring|rotor-scenario|rotor-session|rotor-rig|rotor_rig) '
status=0
for crate in rotor-model rotor-measurement rotor-analysis rotor-scoring rotor-scenario rotor-session; do
  bad=$(cargo tree -e normal -p "$crate" --prefix none 2>/dev/null | grep -E "$forbidden" | sort -u || true)
  if [[ -n "$bad" ]]; then
    echo "crate graph: $crate pulls $(echo "$bad" | tr '\n' ' ')" >&2
    status=1
  else
    echo "crate graph: $crate: no DDS, async, plotting or CLI crate"
  fi
done
bad=$(cargo tree -e normal -p ros2-glue --prefix none 2>/dev/null | tail -n +2 | grep -E "$rig" | sort -u || true)
if [[ -n "$bad" ]]; then
  echo "crate graph: ros2-glue depends on the rig: $(echo "$bad" | tr '\n' ' ')" >&2
  status=1
else
  echo "crate graph: ros2-glue: no crate of the rig"
fi
exit $status
