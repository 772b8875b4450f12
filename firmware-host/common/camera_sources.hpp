#pragma once
// The camera source kinds on a transport that this program links (drivers/camera/ros2, drivers/camera/ros1), added
// to camera::open_source(). Header only: the targets define GRCONV_HAVE_CAMERA_ROS2 / _ROS1 for what links them,
// so a program built without a transport names none of its code.
#ifdef GRCONV_HAVE_CAMERA_ROS2
#include "drivers/camera/ros2/ros2_image_source.hpp"
#endif
#ifdef GRCONV_HAVE_CAMERA_ROS1
#include "drivers/camera/ros1/ros1_image_source.hpp"
#endif

namespace grconv {

inline void add_linked_camera_sources() {
#ifdef GRCONV_HAVE_CAMERA_ROS2
  camera::add_ros2_source_kind();
#endif
#ifdef GRCONV_HAVE_CAMERA_ROS1
  camera::add_ros1_source_kind();
#endif
}

}  // namespace grconv
