# A fault appears at constant speed and then deepens: the envelope spectrum
# of the housing accelerations shows fi = Nb·ro·|fH − fL|/(ri + ro) only
# after the onset, and the ground truth switches at the same sample.
description: inner-ring defect onset at 700 rad/s, then growth from 20 to 30 µm
rig: defect
set:
  defect.present: false      # start healthy
duration: 6.0
speed:
  - { hold: 700.0, for: 6.0 }
events:
  - at: 2.0                  # s: the defect appears (PHYSICS.md §6 geometry)
    defect: { present: true, depth: 20.0e-6, length: 10.0e-3, initial_angle: 0.0 }
  - at: 3.5                  # s: and deepens by 5 µm/s up to 30 µm (2 s)
    defect_growth: { depth_rate: 5.0e-6, until_depth: 30.0e-6 }
