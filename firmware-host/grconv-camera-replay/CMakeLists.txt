# grconv-camera-replay: a frame folder published as a ROS 2 camera driver does (and with ROS 1 built, as a ROS 1
# one does: drivers/ros1's image publisher).
set(libs grconv::camera grconv::camera_ros2 grconv::dds grconv::program_common CLI11::CLI11)
if(GRCONV_WITH_ROS1)
  list(APPEND libs grconv::ros1)
endif()
grconv_program(grconv-camera-replay SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bad_frames.cpp LIBS ${libs})
