# A four-support rig: preset `sfd` with a fourth support position, `hp_rear`
# (rotor_model::positions), between the HP disc and the inter-shaft bearing,
# and a damper there. Use it as `--preset config/four_supports.yaml` (CLI) or
# `-p preset:=config/four_supports.yaml` (node). SI units throughout.
rotors:
  lp: { mass: 97.37, diametral_inertia: 1.8454, polar_inertia: 3.6907 }
  hp: { mass: 108.30, diametral_inertia: 2.0060, polar_inertia: 4.0119 }
geometry: { l1: 0.9188, l2: 1.1122, l3: 0.5120, l4: 0.6243, l5: 1.0127 }
supports:
  lp_front: { stiffness: 1.1e7, damping: 655.0 }
  lp_rear: { stiffness: 1.1e7, damping: 655.0 }
  hp_front: { stiffness: 1.1e7, damping: 690.0 }
  hp_rear: { stiffness: 1.1e7, damping: 690.0, axial: -0.3 }   # m from the HP disc
unbalance: { lp_eccentricity: 1.5e-5, hp_eccentricity: 1.0e-5 }
drive:
  speed_ratio: 1.3
  initial_lp_speed: 314.159  # rad/s (50 Hz), held until commanded
  max_lp_speed: 1000.0       # rad/s, commands above are refused
  max_ramp_rate: 2000.0      # rad/s², commands above are refused
  max_speed_ratio: 2.0       # λ above is refused (bounds the HP speed)
  speed_fluctuation: 0.0      # relative RMS of a random speed fluctuation (README "Realism levels")
  speed_fluctuation_seed: 0
bearing:
  rollers: 34
  inner_radius: 0.058
  outer_radius: 0.066
  contact_stiffness: 1.0e9   # N/m^(10/9)
  exponent: 1.1111111111111112   # 10/9, line contact
  clearance: 30.0e-6
  slip: 0.0                  # relative RMS cage slip (PHYSICS.md §3); 0 = rolling without slip
  slip_correlation_time: 0.02   # s, Ornstein-Uhlenbeck
  slip_seed: 0
defect:
  present: false
  depth: 20.0e-6
  length: 10.0e-3
  initial_angle: 0.0
  location: inner            # inner | outer | roller (PHYSICS.md §3)
  waviness: 0                # N > 0: N waves of peak-to-peak depth around the surface instead of a groove
dampers:
  lp_front: { enabled: false, journal_radius: 0.065, land_length: 18.0e-3, clearance: 0.2e-3, viscosity: 6.762e-3 }
  lp_rear: { enabled: false, journal_radius: 0.0725, land_length: 18.0e-3, clearance: 0.2e-3, viscosity: 6.762e-3 }
  hp_front: { enabled: false, journal_radius: 0.119, land_length: 18.0e-3, clearance: 0.2e-3, viscosity: 6.762e-3 }
  hp_rear: { enabled: false, journal_radius: 0.119, land_length: 18.0e-3, clearance: 0.2e-3, viscosity: 6.762e-3 }
  wall: { eccentricity_limit: 0.95, contact_stiffness: 1.0e9 }
gravity: 9.8
solver: { time_step: 1.953125e-5 }  # 1/51200 s: 25.6 kHz sampling every 2 steps; README "Step size"
acquisition:
  sample_rate_hz: 25600.0    # every 2nd integration step
  block_size: 512            # samples per channel per message (20 ms)
node:
  real_time_factor: 1.0      # 1 = wall clock, N = N× faster, 0 = as fast as possible
  tick_period_s: 0.01        # wall-clock timer period
  state_rate_hz: 20.0        # `state` topic rate (sim time)
  status_period_s: 5.0       # console status line period (wall time)
  on_blow_up: reset          # reset | hold
# Sensor chains (src/sensors): the defaults but for the accelerometer sensitivity.
# Accelerometers on the four support housings and eddy-current probes at the
# four supports, x and y each, sampled at acquisition.sample_rate_hz (the
# channels follow the supports: rotor_measurement::channels).
sensors:
  kind: realistic            # realistic | ideal (ideal: every D-th physical value, untouched)
  seed: 0                    # noise seed; channel c draws from ChaCha8 stream c
  anti_alias:                # digital low-pass at the step rate, before keeping every D-th step
    enabled: true
    order: 12                # Butterworth
    corner_fraction: 0.45    # −3 dB corner / output rate: 11.52 kHz at 25.6 kHz
  accelerometers:            # output m/s²
    sensitivity: 0.0010197162129779284  # V/(m/s²) = 10 mV/g (default 100 mV/g): this rig's
                                        # bearing impacts reach ~160 g, past a 100 mV/g ±5 V input
                                        # (the housing resonance still clips a few, counted)
    noise: { enabled: true, density: 4.903325e-5 }   # (m/s²)/√Hz one-sided = 5 µg/√Hz
    high_pass: { enabled: true, corner_hz: 0.5 }     # IEPE coupling, first order
    adc: { enabled: true, bits: 24, range_v: 5.0 }   # ±5 V, LSB = 10 V / 2^24
    housing_resonance: { enabled: true, frequency_hz: 5000.0, damping_ratio: 0.03 }
  probes:                    # output m: the gap, gap + displacement
    gap: 1.25e-3             # m, reading at zero displacement
    min_gap: 0.25e-3         # m, linear range; readings clip to it
    max_gap: 2.25e-3
    noise: { enabled: true, density: 1.0e-9 }        # m/√Hz one-sided
# Signal environment added to the housing accelerometers (README "Realism levels"):
# paper (the papers' rig as it stands, nothing added) | lab | engine.
realism: paper
