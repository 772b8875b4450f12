# baxter_core_msgs/JointCommand, field for field. No header: receivers judge freshness by the sample's
# source timestamp. Topic: /robot/limb/<left|right>/joint_command.
int32 POSITION_MODE=1
int32 VELOCITY_MODE=2
int32 TORQUE_MODE=3
int32 RAW_POSITION_MODE=4
uint32 MAX_JOINTS=32          # the joints of one command (a Baxter limb has 7)
uint32 MAX_JOINT_NAME=64

int32 mode                    # *_MODE
float64[] command         # rad, rad/s or N*m by mode, one per name
string[] names        # e.g. "left_s0" ... "left_w2"
