# Snapshot of the simulated rig's state, published periodically.

# stamp: time of the snapshot (simulation time mapped onto ROS time); frame_id: "rig".
std_msgs/Header header

# Simulation time since start [s].
float64 sim_time_s

# Low-pressure (LP) rotor speed [rad/s].
float64 lp_speed_rad_s

# High-pressure (HP) rotor speed [rad/s].
float64 hp_speed_rad_s

# LP rotor angle, wrapped to [0, 2*pi) [rad].
float64 lp_angle_rad

# HP rotor angle, wrapped to [0, 2*pi) [rad].
float64 hp_angle_rad

# Current HP/LP speed ratio.
float64 speed_ratio

# LP speed the rig is ramping towards [rad/s].
float64 target_lp_speed_rad_s

# The rig's support positions, in support order (the rig file's `supports`;
# the presets: lp_front, lp_rear, hp_front). At most 6. Each sfd_* array below
# has exactly one entry per support, in this order.
string[] support_names

# Squeeze film damper states (true = enabled), one per support.
bool[] sfd_enabled

# Largest eccentricity ratio e/cl of each damper's journal since the previous
# state message, whether the damper is on or off (above 1: beyond the clearance),
# one per support.
float64[] sfd_max_eccentricity
# Integration steps that ended with a journal against its damper's wall, since
# the simulation started (all dampers; see docs/PHYSICS.md 8.2).
uint64 sfd_wall_contacts

# The (first) local defect of the inter-shaft bearing.
# Whether a defect is present.
bool defect_present
# Defect depth [m].
float64 defect_depth_m
# Defect length along the raceway [m].
float64 defect_length_m
# Angular span of the defect on the surface that carries it [rad].
float64 defect_span_rad
# Current angle of the defect's leading edge [rad]: on its ring, in the fixed frame; for a
# roller defect, the spot's angle on roller 1 from the outward radial direction.
float64 defect_angle_rad

# Characteristic frequencies at the current speeds [Hz].
# Cage (roller set) rotation frequency.
float64 cage_freq_hz
# LP shaft rotation frequency.
float64 lp_freq_hz
# HP shaft rotation frequency.
float64 hp_freq_hz
# Inner-ring defect frequency.
float64 inner_defect_freq_hz
# Outer-ring defect frequency.
float64 outer_defect_freq_hz
# Roller pass frequency.
float64 roller_pass_freq_hz

# Fault ground truth (docs/PHYSICS.md section 3).
# Location of the (first) defect, a DefectCommand LOCATION_* constant (0 without a defect).
uint8 defect_location
# Number of defects present: the first and the rig file's further ones.
uint32 defect_count
# Simulation time at which the (first) defect appeared [s] (0 without a defect; a change of
# size or place keeps it).
float64 defect_onset_s
# The first defect's characteristic line (fi, fo or 2*fs) at the current speeds [Hz], 0 without.
float64 defect_freq_hz
# A roller's spin relative to the cage, fs [Hz].
float64 roller_spin_freq_hz
# Roller-defect line 2*fs [Hz].
float64 roller_defect_freq_hz
# Actual cage angle, with slip, wrapped to [0, 2*pi) [rad].
float64 cage_angle_rad
# Actual slip: relative deviation of the cage's speed over the inner ring from rolling without slip.
float64 cage_slip

# Simulated seconds per wall-clock second over the last reporting interval.
float64 real_time_factor

# Number of simulation steps that missed their real-time deadline since start.
uint64 overruns

# Number of commands refused (invalid values) since start.
uint64 refused_commands
