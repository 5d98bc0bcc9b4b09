# Switch each squeeze film damper (SFD) on (true) or off (false).

# One entry per support of the rig, in support order (RigState.support_names;
# the presets: lp_front, lp_rear, hp_front). Any other length is refused.
bool[] enabled
