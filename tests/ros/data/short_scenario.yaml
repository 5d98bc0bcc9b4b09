# 1 s for the bag tests (tests/ros/test_bag.py, tests/record.rs uses its own
# copy): hold 700 rad/s, ramp to 720 rad/s, the defect removed at 0.5 s.
description: short recording test
rig: defect
duration: 1.0
speed:
  - { hold: 700.0, for: 0.3 }
  - { ramp: 720.0, rate: 100.0 }
events:
  - { at: 0.5, defect: { present: false } }
