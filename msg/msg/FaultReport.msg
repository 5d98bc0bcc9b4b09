# A diagnosis node's verdict, published on /rig/fault_reports (reliable).

uint8 LOCATION_INNER=0
uint8 LOCATION_OUTER=1
uint8 LOCATION_ROLLER=2
uint8 LOCATION_UNKNOWN=255

# stamp: simulation time of the newest sample the verdict rests on; frame_id: free.
std_msgs/Header header

# Name of the detector (free text, shown in scores).
string detector

# true: the detector finds a bearing fault now.
bool fault

# Where it places the fault: one of the LOCATION_* constants (DefectCommand's, plus UNKNOWN).
uint8 location

# The characteristic line it found [Hz]; NaN if none.
float64 frequency_hz

# How sure it is, 0 to 1.
float64 confidence
