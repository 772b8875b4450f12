# Frame sources: Cornell/Jacquard/replay files, synthetic scenes, V4L2 cameras; pacing and intrinsics look-up.
# ros2:NS (a ROS 2 camera driver's topics over DDS) is built with DDS only; ros1:NS is added by drivers/ros1.
grconv_library(camera DEPS grconv::runtime grconv::scenes grconv::calib ${OpenCV_LIBS}
  EXCLUDE "ros2_image_source" "ros1_image_source")
if(GRCONV_WITH_DDS)
  target_sources(grconv_camera PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ros2_image_source.cpp)
  target_link_libraries(grconv_camera PUBLIC grconv::dds)
  target_compile_definitions(grconv_camera PRIVATE GRCONV_CAMERA_ROS2)
endif()
