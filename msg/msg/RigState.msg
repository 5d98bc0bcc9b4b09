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

# Shaft rotation frequencies at the current speeds [Hz] (what a tachometer shows).
# The ground truth (defects, bearing lines, cage) is on /rig/truth (RigTruth), not here.
# LP shaft rotation frequency.
float64 lp_freq_hz
# HP shaft rotation frequency.
float64 hp_freq_hz

# Simulated seconds per wall-clock second over the last reporting interval.
float64 real_time_factor

# Number of simulation steps that missed their real-time deadline since start.
uint64 overruns

# Number of commands refused (invalid values) since start.
uint64 refused_commands
