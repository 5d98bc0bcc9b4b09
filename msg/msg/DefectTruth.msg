# One defect of the inter-shaft bearing as the simulation has it (ground truth).

# Where it sits: a DefectCommand LOCATION_* constant (inner 0, outer 1, roller 2).
uint8 location
# Defect depth [m].
float64 depth_m
# Defect length along the surface that carries it [m].
float64 length_m
# Angular span on that surface [rad].
float64 span_rad
# Current angle of the leading edge [rad] (DefectCommand's convention, in the fixed frame).
float64 angle_rad
# Simulation time at which the defect appeared [s] (0 when present from the start).
float64 onset_s
# Its characteristic line at the current speeds (fi, fo or 2*fs; waviness: its lowest line) [Hz].
float64 line_hz
