# The SFD paper's experiment, live: the `sfd` rig held on its first-order
# resonance (385 rad/s, LP orbit about 265 µm with the dampers off, the LP
# rear journal at 1.5 times its clearance), all three dampers switched on at
# 2 s. The orbit falls to the SFD-on run-up's 71 µm (PHYSICS.md §8.2).
description: 385 rad/s resonance, all three SFDs switched on at 2 s
rig: sfd
duration: 4.0
speed:
  - { hold: 385.0, for: 4.0 }
events:
  - at: 2.0
    sfd: { lp_front: true, lp_rear: true, hp_front: true }
