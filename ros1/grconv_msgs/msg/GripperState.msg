# Topic: /robot/end_effector/<left|right>_gripper/state.
std_msgs/Header header
string gripper
bool enabled
bool calibrated
bool ready
bool moving
bool gripping                 # closed on an object (stopped before fully closed)
bool missed                   # closed fully without an object
bool error
float64 position              # 0 closed ... 100 open
float64 force                 # 0 ... 100
uint32 command_id             # the last applied GripperCommand.command_id
