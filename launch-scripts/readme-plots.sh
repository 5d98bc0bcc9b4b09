#!/usr/bin/env bash
# Regenerates the plots the README shows (docs/*.png) from the current code,
# with the README's own commands, so that a picture never shows an older
# release. About a minute on 2 cores (the sweep is most of it).
#
#   launch-scripts/readme-plots.sh        # builds the tool (release) if needed
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p rotor-rig
T=./target/release/rotor-rig
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# "The offline tool": the run-up and run-down of preset defect.
$T sweep --preset defect --from 550 --to 900 --step 2 --direction both \
  --out "$out/sweep.csv" --plot docs/sweep_defect.png
# The SFD rig at its LP resonance, the three dampers switched on at 1.5 s.
$T simulate --preset sfd --speed 385 --duration 3 --dampers-on-at 1.5 \
  --out "$out/sim_sfd.csv" --plot docs/sfd_switch.png
# The Campbell diagram with its critical speeds.
$T modes --preset defect --bearing static --from 0 --to 1000 --campbell docs/campbell_defect.png >/dev/null
# "For diagnosis users": the envelope spectrum of the faulty rig.
$T envelope --preset defect --speed 700 --support lp-rear --axis y \
  --band 4000 6000 --plot docs/envelope_defect.png
echo "readme-plots: wrote docs/sweep_defect.png docs/sfd_switch.png docs/campbell_defect.png docs/envelope_defect.png"
