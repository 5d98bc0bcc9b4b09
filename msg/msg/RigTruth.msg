# Ground truth of the simulated rig: what a real rig would not tell a diagnosis node.
# Published on /rig/truth at the state rate, stamped like the RigState of the same instant.
# A detector under test must not subscribe to it (rotor-rig evaluate refuses one that does).

# stamp: time of the snapshot (as RigState's); frame_id: "rig".
std_msgs/Header header

# Simulation time since start [s].
float64 sim_time_s

# Every defect present now (empty: healthy bearing), the first one first.
DefectTruth[] defects

# Actual cage angle, with slip, wrapped to [0, 2*pi) [rad].
float64 cage_angle_rad
# Actual slip: relative deviation of the cage's speed over the inner ring from rolling without slip.
float64 cage_slip

# Characteristic frequencies at the current speeds, without slip [Hz].
float64 cage_freq_hz
float64 inner_defect_freq_hz
float64 outer_defect_freq_hz
float64 roller_spin_freq_hz
float64 roller_defect_freq_hz
float64 roller_pass_freq_hz

# Mean slip at the bearing's present load: the fraction by which the cage rolls slower over
# the inner ring than rolling without slip (PHYSICS.md section 3, "Slip"; 0 without mean slip).
float64 mean_slip
# The first defect's lines where they sit with that mean slip [Hz] (the kinematic line of
# defects[0] is its line_hz; a waviness makes up to three lines, or none; empty when healthy).
float64[<=3] slipping_defect_lines_hz
# Run to failure (a scenario's `degradation` event, docs/PHYSICS.md §3 "Run to failure"), in seconds of
# the bearing's life, NaN without one: the life the snapshot being played stands for, when in that life
# the defect appeared (the onset), and the life left until failure (the remaining useful life).
float64 life_s
float64 degradation_onset_life_s
float64 remaining_useful_life_s
