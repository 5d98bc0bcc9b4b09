# Insert, change or remove the inner-ring defect of the inter-shaft bearing.

# true: a defect is present with the geometry below; false: healthy bearing (other fields ignored).
bool present

# Defect depth [m].
float64 depth_m

# Defect length along the raceway circumference [m].
float64 length_m

# Angle of the defect's leading edge on the inner ring when it is inserted [rad].
float64 initial_angle_rad
