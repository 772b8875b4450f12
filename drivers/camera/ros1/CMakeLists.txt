# grconv::camera_ros1: the ros1:NS source, a ROS 1 camera driver's topics, through drivers/ros1's
# Ros1ImageSubscriber (this file is C++20 and names no ROS type).
grconv_library(camera_ros1 DEPS grconv::camera grconv::ros1)
target_compile_definitions(grconv_camera_ros1 PUBLIC GRCONV_HAVE_CAMERA_ROS1=1)
