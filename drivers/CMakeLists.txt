# One target per subsystem, each linking only what it uses (headers from the repository root, as everywhere):
#   grconv::dds     the Cyclone DDS wrapper, the IDL-generated messages, topics and QoS (a transport only)
#   grconv::robot   the arm's hardware interface (RobotInterface, its joint layout given at configure time) and an
#                   arm's joints by name in a joint state; no transport, no kinematics. robot/dds: the arm on
#                   Baxter's DDS topics (grconv::robot_dds)
#   grconv::camera  camera sources (files, V4L2); camera/ros2, camera/ros1: the sources on a transport, camera/synthetic
#   grconv::can     SocketCAN/CANopen, CiA 402 drives, and the arm on CAN drives (a RobotInterface)
#   grconv::ros1    roscpp: a real Baxter through its SDK's topics, the image subscriber, the ROS 1 visuals
# drivers/clock/clock.hpp (header only) is the clock every subsystem stamps with.
# GRCONV_WITH_DDS=OFF drops grconv::dds and what is built on it. A transport that needs a package of its own
# (ROS 1) is behind its option.
# On by default: driving a real Baxter is a core feature. Cross builds have no arm64 roscpp in their sysroot.
set(ros1_default ON)
if(CMAKE_CROSSCOMPILING)
  set(ros1_default OFF)
endif()
option(GRCONV_WITH_ROS1 "Build the ROS 1 (roscpp) interface to a real Baxter: grconv::ros1" ${ros1_default})
if(GRCONV_WITH_DDS)
  add_subdirectory(dds)
endif()
add_subdirectory(robot)
add_subdirectory(camera)
add_subdirectory(can)
if(GRCONV_WITH_ROS1)
  add_subdirectory(ros1)
endif()
