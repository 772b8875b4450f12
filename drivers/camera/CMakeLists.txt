# Frame sources the edge node ships: Cornell/Jacquard/replay folders, V4L2 cameras, a ROS 2 camera driver's
# topics over DDS (ros2:NS, built with DDS only; ros1:NS is added by drivers/ros1); pacing and intrinsics look-up.
# Runtime libraries only: the edge node does not link the offline tools.
grconv_library(camera DEPS grconv::runtime grconv::calib ${OpenCV_LIBS}
  EXCLUDE "/synthetic/" "ros2_image_source" "ros1_image_source" "camera_topic_types")
if(GRCONV_WITH_DDS)
  # The ros2: source's own reading of sensor_msgs (camera_topic_types.hpp).
  idlc_generate(TARGET grconv_camera_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/camera_topics.idl
    WARNINGS no-implicit-extensibility)
  target_sources(grconv_camera PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/ros2_image_source.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/camera_topic_types.cpp)
  target_link_libraries(grconv_camera PUBLIC grconv::dds grconv_camera_msgs)
  target_compile_definitions(grconv_camera PRIVATE GRCONV_CAMERA_ROS2)
endif()
# The synthetic scene generator as a live camera, for tests and benchmarks (it links the offline tools).
add_subdirectory(synthetic)
