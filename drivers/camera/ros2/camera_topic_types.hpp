#pragma once
// The ros2: source's topic types (idl/camera_topics.idl) under ROS 2's type names, "sensor_msgs::msg::dds_::Image_"
// and "sensor_msgs::msg::dds_::CameraInfo_", and without XTypes type information: Cyclone then matches them by
// type name with a camera driver's writers and readers, as it matches every ROS 2 node's (which carry none).
#include <dds/dds.h>

#include "camera_topics.h"

namespace grconv::camera {

using CameraImage = grconv_camera_dds__Image_;
using CameraInfoSample = grconv_camera_dds__CameraInfo_;

const dds_topic_descriptor_t* ros_image_type();
const dds_topic_descriptor_t* ros_camera_info_type();

}  // namespace grconv::camera
