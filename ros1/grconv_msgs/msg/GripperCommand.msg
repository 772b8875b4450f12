# Baxter's gripper scale: position 0 = closed ... 100 = open; force 0 ... 100 % of the maximum.
# Topic: /robot/end_effector/<left|right>_gripper/command.
int32 GO=1                    # move to position with force
int32 STOP=2                  # hold where it is
int32 CALIBRATE=3             # find the travel limits
uint32 MAX_GRIPPER_NAME=32    # "left_gripper" | "right_gripper"; GripperState uses it too

std_msgs/Header header
string gripper            # "left_gripper" | "right_gripper"
int32 command                 # GO | STOP | CALIBRATE
float64 position
float64 force
uint32 command_id             # echoed in GripperState.command_id once applied
