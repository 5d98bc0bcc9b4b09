# The coast-down of runup_15pct.yaml: 805 → 595 rad/s (700 rad/s ± 15 %)
# in 4 s with the default inner-ring defect.
#   rotor-rig record --scenario config/scenarios/coastdown_15pct.yaml --out out/coastdown_15pct
description: coast-down 805 → 595 rad/s (700 rad/s ± 15 %) in 4 s, inner-ring defect, realism lab
rig: defect
set:
  realism: lab
duration: 5.0
speed:
  - { hold: 805.0, for: 1.0 }
  - { ramp: 595.0, rate: 52.5 }
