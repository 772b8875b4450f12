<?xml version="1.0"?>
<package format="2">
  <name>grconv_msgs</name>
  <version>0.1.0</version>
  <description>Messages of grconv-edge for ROS 1: grasps per camera frame, edge-node status, and the robot-side
    joint and gripper types, with the fields of the ROS 2 package ros2/grconv_msgs (ROS 1 has no bounded
    strings or sequences; the bounds stay as constants). grconv-edge --ros1-publish sends GraspArray.</description>
  <maintainer email="grconv-edge@example.invalid">grconv-edge</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
