# Run-up of the healthy `defect` rig through both main resonances
# (PHYSICS.md §6: one excited by the HP speed, one by the LP speed, within
# ω1 = 550 … 900 rad/s), slow enough to be quasi-steady, then a short dwell.
#   rotor-rig record --scenario config/scenarios/runup.yaml …
description: run-up 500 → 950 rad/s at 25 rad/s², healthy bearing
rig: defect                  # a preset name, or a rig file relative to this file
set:
  defect.present: false      # healthy: the resonances without the fault's extra peaks
duration: 19.0               # s of simulated time
speed:
  - { hold: 500.0, for: 0.5 }        # rad/s, at once, then 0.5 s to settle
  - { ramp: 950.0, rate: 25.0 }      # rad/s at rad/s²: 18 s
  - { dwell: 0.5 }
