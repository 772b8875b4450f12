# A span of ROS time: seconds and nanoseconds (nanosec in [0, 1e9)).
int32 sec
uint32 nanosec
