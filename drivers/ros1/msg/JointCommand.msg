# Set-points for one limb, sent on /robot/limb/<limb>/joint_command. `command[i]` is meant for the joint
# named `names[i]`; the unit follows `mode` (rad, rad/s or N·m). The robot holds its position when no
# command has arrived for 0.2 s.
int32 mode
float64[] command
string[]  names

int32 POSITION_MODE=1
int32 VELOCITY_MODE=2
int32 TORQUE_MODE=3
int32 RAW_POSITION_MODE=4
