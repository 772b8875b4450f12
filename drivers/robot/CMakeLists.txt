# The arm as the controller sees it (RobotInterface), shared checks, a limb's joints by name. The arms behind it
# live with their transport (drivers/can: CiA 402 drives, drivers/ros1: a real Baxter) or here (dds/: Baxter's
# DDS topics and the simulated arm).
grconv_library(robot DEPS grconv::calib grconv::base EXCLUDE "/dds/")
if(GRCONV_WITH_DDS)
  add_subdirectory(dds)
endif()
