# grconv::camera_ros2: the ros2:NS source, a ROS 2 camera driver's image and camera_info topics over DDS, read with
# its own IDL of those types (idl/camera_topics.idl, camera_topic_types.hpp).
idlc_generate(TARGET grconv_camera_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/camera_topics.idl
  WARNINGS no-implicit-extensibility)
grconv_library(camera_ros2 DEPS grconv::camera grconv::dds grconv_camera_msgs)
target_compile_definitions(grconv_camera_ros2 PUBLIC GRCONV_HAVE_CAMERA_ROS2=1)
