#pragma once
// A transport's image and camera_info messages as plain views (no ROS types, C++17), so that each transport
// (DDS, roscpp) hands them to the same decoding and pairing (image_topics.hpp).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace grconv::camera {

struct ImageView {
  int64_t stamp_ns = 0;  // header.stamp
  std::string_view frame_id;
  uint32_t width = 0, height = 0, step = 0;
  std::string_view encoding;
  bool big_endian = false;
  const uint8_t* data = nullptr;
  size_t size = 0;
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
