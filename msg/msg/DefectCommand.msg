# Insert, change or remove the (first) local defect of the inter-shaft bearing.

# Where the defect sits: on the inner ring (turns with the LP rotor), the outer ring
# (turns with the HP rotor) or the surface of roller 1 (meets both races).
uint8 LOCATION_INNER=0
uint8 LOCATION_OUTER=1
uint8 LOCATION_ROLLER=2

# true: a defect is present with the geometry below; false: healthy bearing (other fields ignored).
bool present

# Defect depth [m].
float64 depth_m

# Defect length along the surface that carries it (raceway or roller) [m].
float64 length_m

# Angle of the defect's leading edge when it is inserted [rad]: on its ring; for a roller
# defect, the spot's angle on the roller from the outward radial direction.
float64 initial_angle_rad

# One of the LOCATION_* constants (0, inner, when left out); any other value is refused.
uint8 location
