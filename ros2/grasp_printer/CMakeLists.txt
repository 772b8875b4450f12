# Built by colcon in a ROS 2 workspace next to grconv_msgs (docs/ros2.md); not part of grconv-edge's build.
cmake_minimum_required(VERSION 3.16)
project(grasp_printer)

find_package(ament_cmake REQUIRED)
find_package(rclcpp REQUIRED)
find_package(grconv_msgs REQUIRED)

add_executable(grasp_printer src/grasp_printer.cpp)
target_compile_features(grasp_printer PRIVATE cxx_std_17)
ament_target_dependencies(grasp_printer rclcpp grconv_msgs)
install(TARGETS grasp_printer DESTINATION lib/${PROJECT_NAME})

ament_package()
