# The running score of the fault reports of one run against the rig's own truth, on /rig/score.
# Definitions: README "Scoring a detector" (a run is one job).

# stamp: simulation time of the newest truth the score rests on.
std_msgs/Header header

# The detector of the last report ("" before the first).
string detector

# Reports received so far, and how many of them said fault = true.
uint64 reports
uint64 fault_reports

# Whether the truth had a defect present so far, and its onset [s] (NaN when healthy).
bool faulty
float64 onset_s

# A fault = true report stamped at or after onset; its delay after onset [s] (NaN if none).
bool detected
float64 delay_s

# The first fault = true report at or after onset named a true location.
bool location_correct

# A fault = true report while the truth was healthy (before onset, or in a healthy run).
bool false_alarm
