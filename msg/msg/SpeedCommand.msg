# Command the rig's shaft speeds.

# Target speed of the low-pressure (LP) rotor [rad/s].
float64 target_lp_speed_rad_s

# Rate at which the LP speed ramps towards the target [rad/s^2]; must be > 0.
float64 ramp_rate_rad_s2

# HP/LP speed ratio to hold (hp_speed = speed_ratio * lp_speed); 0 = keep the current ratio.
float64 speed_ratio
