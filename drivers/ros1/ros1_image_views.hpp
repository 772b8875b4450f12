#pragma once
// roscpp's camera messages as the views the pairing takes (drivers/camera/views/image_views.hpp), as the subscriber
// hands them over. C++17 and ROS types: for this library's sources and the ROS 1 fuzz helpers only.
#include <sensor_msgs/CameraInfo.h>

#include "drivers/camera/views/image_views.hpp"
#include "drivers/ros1/bounded_image.hpp"

namespace grconv::ros1 {

// Views into the message: it must outlive them.
camera::ImageView view(const BoundedImage& m);
camera::CameraInfoView view(const sensor_msgs::CameraInfo& m);

}  // namespace grconv::ros1
