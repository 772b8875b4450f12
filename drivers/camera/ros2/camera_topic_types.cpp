#include "drivers/camera/ros2/camera_topic_types.hpp"

#include <cstdint>

namespace grconv::camera {
namespace {

dds_topic_descriptor_t under_ros_name(const dds_topic_descriptor_t& d, const char* ros_type) {
  return {d.m_size,  d.m_align, d.m_flagset & ~uint32_t(DDS_TOPIC_XTYPES_METADATA),
          d.m_nkeys, ros_type,  d.m_keys,
          d.m_nops,  d.m_ops,   d.m_meta,
          {},        {},        d.restrict_data_representation};
}

}  // namespace

const dds_topic_descriptor_t* ros_image_type() {
  static const dds_topic_descriptor_t type = under_ros_name(grconv_camera_dds__Image__desc,
                                                            "sensor_msgs::msg::dds_::Image_");
  return &type;
}

const dds_topic_descriptor_t* ros_camera_info_type() {
  static const dds_topic_descriptor_t type = under_ros_name(grconv_camera_dds__CameraInfo__desc,
                                                            "sensor_msgs::msg::dds_::CameraInfo_");
  return &type;
}

}  // namespace grconv::camera
