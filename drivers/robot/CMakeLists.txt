# The arm as the controller sees it (RobotInterface, a joint layout given at configure time), shared checks, an
# arm's joints by name. No kinematics: the controller's model (calib/kinematics) stays above this layer. The arms
# behind it live with their transport (drivers/can: CiA 402 drives, drivers/ros1: a real Baxter) or here (dds/:
# Baxter's DDS topics and the simulated arm).
grconv_library(robot DEPS grconv::base EXCLUDE "/dds/")
if(GRCONV_WITH_DDS)
  add_subdirectory(dds)
endif()
