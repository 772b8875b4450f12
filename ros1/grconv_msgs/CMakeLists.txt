cmake_minimum_required(VERSION 3.0.2)
project(grconv_msgs)

# A catkin workspace on the ROS 1 machine builds this package (catkin_make / catkin build); grconv-edge's own
# build generates the same headers with Debian's gencpp and genpy (drivers/ros1/visuals/CMakeLists.txt).
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

add_message_files(
  FILES
  EdgeStatus.msg
  Grasp.msg
  GraspArray.msg
  GripperCommand.msg
  GripperState.msg
  JointCommand.msg
  JointState.msg
  StageLatency.msg
)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs)
