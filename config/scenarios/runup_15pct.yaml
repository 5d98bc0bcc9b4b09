# A run-up of ±15 % in 4 s around 700 rad/s with the default inner-ring
# defect (issue 15's varying-speed regime): over time the defect's line fi
# sweeps 0.85·fi … 1.15·fi, which spreads it over about 150 bins of a 4 s
# envelope spectrum; in the shaft's angle (order tracking from the LP
# keyphasor, `rotor_analysis::order`) it stays at one order.
#   rotor-rig record --scenario config/scenarios/runup_15pct.yaml --out out/runup_15pct
description: run-up 595 → 805 rad/s (700 rad/s ± 15 %) in 4 s, inner-ring defect, realism lab
rig: defect                  # a preset name, or a rig file relative to this file
set:
  realism: lab               # the sensors' noise, slip and speed fluctuation of a lab rig
duration: 5.0                # s of simulated time
speed:
  - { hold: 595.0, for: 1.0 }        # rad/s at once, then 1 s to settle
  - { ramp: 805.0, rate: 52.5 }      # rad/s at rad/s²: 210 rad/s in 4 s
