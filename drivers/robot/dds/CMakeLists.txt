# grconv::robot_dds: DdsRobot, the arm on Baxter's DDS topics (the simulated Baxter, a DDS bridge) behind
# grconv::robot's interface.
grconv_library(robot_dds DEPS grconv::robot grconv::dds)
