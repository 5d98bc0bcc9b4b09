# Run-up of the `sfd` rig from 30 to 110 Hz with its dampers off, all three
# switched on half way: the second main resonance is passed with the films
# acting.
description: run-up 30 → 110 Hz at 20 rad/s², SFDs switched on at 12 s
rig: sfd
duration: 27.0
speed:
  - { hold: 188.5, for: 1.0 }        # 30 Hz
  - { ramp: 691.2, rate: 20.0 }      # 110 Hz, 25.1 s
  - { dwell: 0.5 }
events:
  - at: 12.0
    sfd: { lp_front: true, lp_rear: true, hp_front: true }
