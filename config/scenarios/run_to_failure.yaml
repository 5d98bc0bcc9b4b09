# Run to failure (issue 15, item 7): the inner ring of the `defect` rig from
# new to failure over 200 h of running, played as 40 snapshots of 0.5 s at
# 700 rad/s, one every 5.1 h of life, as the IMS and FEMTO/PRONOSTIA
# run-to-failure sets were recorded (docs/PHYSICS.md §3, "Run to failure").
# Stable (healthy) to 55 % of the life; then a spall appears at 0.3 mm × 5 µm
# and grows slowly (onset phase) to 80 %, then ever faster (accelerating
# phase) to 4 mm × 60 µm at failure, at random (seeded); the surfaces roughen
# with the wear, to 10 × new at failure (the bearing's broadband noise with
# them). The truth (/rig/truth) carries each snapshot's life, the onset and
# the remaining useful life (a campaign's labels.yaml also the roughness);
# the housing RMS and kurtosis show the three phases
# (crates/session/tests/run_to_failure.rs).
#   rotor-rig record --scenario run_to_failure --out out/run_to_failure
description: run to failure, inner ring, 200 h in 40 snapshots of 0.5 s at 700 rad/s, realism lab
rig: defect
set:
  realism: lab
  defect.present: false      # new bearing
duration: 20.0               # 40 snapshots × 0.5 s
speed:
  - { hold: 700.0, for: 20.0 }
events:
  - at: 0.0
    degradation:
      life_h: 200.0          # hours of running from new to failure
      snapshots: 40          # the first new, the last at failure
      snapshot_s: 0.5        # s of rig time each
      onset: 0.55            # share of the life: the spall appears
      acceleration: 0.8      # share of the life: its growth accelerates
      length: [0.3e-3, 4.0e-3]   # m, at onset and at failure
      depth: [5.0e-6, 60.0e-6]   # m, at onset and at failure
      roughness: 10.0        # surfaces' RMS roughness at failure, × new
      scatter: 0.15          # spread of the random growth about its mean
      seed: 11
