# Switch each squeeze film damper (SFD) on (true) or off (false).

# Damper at the LP rotor's front bearing.
bool lp_front

# Damper at the LP rotor's rear bearing.
bool lp_rear

# Damper at the HP rotor's front bearing.
bool hp_front
