#pragma once
// A transport's image and camera_info messages as plain views (no ROS types, C++17), so that each transport
// (DDS, roscpp) hands them to the same decoding and pairing (image_topics.hpp).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace grconv::camera {

// The largest image message a source takes (colour or depth, data bytes): 64 MiB holds 4096x4096 32FC1 depth.
// A larger one is refused with the reason before it is decoded, and the transports bound what they hold
// (docs/edge.md "Bounds").
inline constexpr size_t kMaxImageBytes = size_t(64) << 20;
// The longest header.frame_id the sources take: our GraspArray carries it, and its bound is 128 bytes.
inline constexpr size_t kMaxFrameIdBytes = 128;

struct ImageView {
  int64_t stamp_ns = 0;  // header.stamp
  std::string_view frame_id;
  uint32_t width = 0, height = 0, step = 0;
  std::string_view encoding;
  bool big_endian = false;
  const uint8_t* data = nullptr;  // null when the transport did not copy an image over kMaxImageBytes
  size_t size = 0;                // bytes of data, or the size the message declared when it was not copied
  int64_t received_ns = 0;        // the receiver's CLOCK_REALTIME when the message arrived (0: when it is decoded)
};

struct CameraInfoView {
  uint32_t width = 0, height = 0;
  std::string_view distortion_model;
  const double* d = nullptr;
  size_t d_count = 0;
  const double* k = nullptr;  // 9, row-major
  uint32_t binning_x = 0, binning_y = 0;
  uint32_t roi_x = 0, roi_y = 0, roi_width = 0, roi_height = 0;
};

}  // namespace grconv::camera
