#pragma once
// sensor_msgs/Image as our subscribers read it (roscpp's serializer traits for it): the same wire format and md5
// as sensor_msgs/Image, with a bound on what a peer's image costs. C++17 and ROS types: for drivers/ros1's sources
// and the ROS 1 fuzz helpers only.
#include <ros/serialization.h>
#include <sensor_msgs/Image.h>

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera/views/image_views.hpp"

namespace grconv::ros1 {

// sensor_msgs/Image as the subscriber reads it: the same wire format (and md5), but the pixel data is copied
// only when it is within camera::kMaxImageBytes; of a larger image only its declared size is kept (the view
// then has no data and the decoder refuses it with the reason), so that it costs no more than the serialized
// message roscpp already holds (freed after the callback).
struct BoundedImage {
  uint32_t seq = 0;
  ros::Time stamp;
  std::string frame_id, encoding;
  uint32_t height = 0, width = 0, step = 0;
  uint8_t is_bigendian = 0;
  uint32_t declared_bytes = 0;
  std::vector<uint8_t> data;
};

}  // namespace grconv::ros1

namespace ros::message_traits {
template <>
struct MD5Sum<grconv::ros1::BoundedImage> : MD5Sum<sensor_msgs::Image> {};
template <>
struct DataType<grconv::ros1::BoundedImage> : DataType<sensor_msgs::Image> {};
template <>
struct Definition<grconv::ros1::BoundedImage> : Definition<sensor_msgs::Image> {};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<grconv::ros1::BoundedImage> {
  template <typename Stream>
  static void read(Stream& stream, grconv::ros1::BoundedImage& m) {
    stream.next(m.seq);
    stream.next(m.stamp);
    // Strings and the data are length-prefixed: a prefix beyond the message throws StreamOverrunException
    // (the callback then never runs; roscpp logs it), so none allocates more than the message's own size.
    stream.next(m.frame_id);
    stream.next(m.height);
    stream.next(m.width);
    stream.next(m.encoding);
    stream.next(m.is_bigendian);
    stream.next(m.step);
    stream.next(m.declared_bytes);
    if (m.declared_bytes > grconv::camera::kMaxImageBytes) return;
    const uint8_t* in = stream.advance(m.declared_bytes);
    m.data.assign(in, in + m.declared_bytes);
  }
  static uint32_t serializedLength(const grconv::ros1::BoundedImage& m) {
    return uint32_t(4 + 8 + 4 + m.frame_id.size() + 4 + 4 + 4 + m.encoding.size() + 1 + 4 + 4 + m.data.size());
  }
};
}  // namespace ros::serialization
