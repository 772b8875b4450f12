# sensor_msgs/JointState, field for field (bounded). Topic: /robot/joint_states.
uint32 MAX_JOINTS=64          # every joint of the robot (Baxter publishes 19)
uint32 MAX_JOINT_NAME=64

std_msgs/Header header
string[] name
float64[] position        # rad
float64[] velocity        # rad/s
float64[] effort          # N*m
