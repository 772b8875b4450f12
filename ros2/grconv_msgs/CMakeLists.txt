# A ROS 2 interface package: build it in a colcon workspace (docs/ros2.md). It is not part of grconv-edge's own
# CMake build; tests compare these .msg files with drivers/dds/idl (scripts/rosidl_check.py).
cmake_minimum_required(VERSION 3.16)
project(grconv_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/StageLatency.msg"
  "msg/Grasp.msg"
  "msg/GraspArray.msg"
  "msg/EdgeStatus.msg"
  "msg/JointCommand.msg"
  "msg/JointState.msg"
  "msg/GripperCommand.msg"
  "msg/GripperState.msg"
  DEPENDENCIES builtin_interfaces std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
