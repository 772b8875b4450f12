# Frame sources the edge node ships: Cornell/Jacquard/replay folders, V4L2 cameras, a ROS 2 camera driver's
# topics over DDS (ros2:NS, built with DDS only; ros1:NS is added by drivers/ros1); pacing and intrinsics look-up.
# Runtime libraries only: the edge node does not link the offline tools.
grconv_library(camera DEPS grconv::runtime grconv::calib ${OpenCV_LIBS}
  EXCLUDE "/synthetic/" "ros2_image_source" "ros1_image_source")
if(GRCONV_WITH_DDS)
  target_sources(grconv_camera PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ros2_image_source.cpp)
  target_link_libraries(grconv_camera PUBLIC grconv::dds)
  target_compile_definitions(grconv_camera PRIVATE GRCONV_CAMERA_ROS2)
endif()
# The synthetic scene generator as a live camera, for tests and benchmarks (it links the offline tools).
add_subdirectory(synthetic)
