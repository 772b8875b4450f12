#pragma once
// Shared by the camera-message fuzz targets: the contract of drivers/camera/image_topics' decoding (restated here,
// independently of image_topics.cpp), checked on every message a transport delivers, whatever its bytes.
// A broken contract traps (a finding); so does a refusal that does not say why.
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "drivers/camera/image_topics.hpp"

namespace grconv::fuzz {

inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

// Rows of width * bytes_per_pixel bytes, step apart, inside the message; sizes the pairing can hold.
inline bool layout_fits(const camera::ImageView& m, size_t bytes_per_pixel) {
  if (m.width == 0 || m.height == 0 || m.width > 16384 || m.height > 16384) return false;
  const size_t row = size_t(m.width) * bytes_per_pixel;
  return m.step >= row && m.data && m.size >= size_t(m.step) * (m.height - 1) + row;
}

// The colour decode: rgb8 / bgr8 / rgba8 only, into R, G, B, every pixel from its own place in the message.
inline void check_colour(const camera::ImageView& m, cv::Mat& rgb) {
  const std::string why = camera::decode_colour_image(m, rgb);
  if (!why.empty()) return;
  const size_t channels = m.encoding == "rgba8" ? 4 : 3;
  require(m.encoding == "rgb8" || m.encoding == "bgr8" || m.encoding == "rgba8");
  require(layout_fits(m, channels));
  require(rgb.type() == CV_8UC3 && rgb.rows == int(m.height) && rgb.cols == int(m.width));
  const bool swap = m.encoding == "bgr8";
  for (const uint32_t r : {0u, m.height - 1}) {
    for (const uint32_t c : {0u, m.width - 1}) {
      const uint8_t* in = m.data + size_t(r) * m.step + size_t(c) * channels;
      const uint8_t* out = rgb.ptr<uint8_t>(int(r)) + size_t(c) * 3;
      require(out[0] == (swap ? in[2] : in[0]) && out[1] == in[1] && out[2] == (swap ? in[0] : in[2]));
    }
  }
}

// The depth decode: 16UC1 / mono16 millimetres (finite, 0 to 65.535 m) or 32FC1 metres (bit for bit).
inline void check_depth(const camera::ImageView& m, cv::Mat& depth) {
  const std::string why = camera::decode_depth_image(m, depth);
  if (!why.empty()) return;
  const bool millimetres = m.encoding == "16UC1" || m.encoding == "mono16";
  require(millimetres || m.encoding == "32FC1");
  require(!m.big_endian);  // big-endian depth is refused, never misread
  require(layout_fits(m, millimetres ? 2 : 4));
  require(depth.type() == CV_32FC1 && depth.rows == int(m.height) && depth.cols == int(m.width));
  for (const uint32_t r : {0u, m.height - 1}) {
    for (const uint32_t c : {0u, m.width - 1}) {
      const uint8_t* in = m.data + size_t(r) * m.step;
      const float got = depth.at<float>(int(r), int(c));
      if (millimetres) {
        uint16_t mm;
        std::memcpy(&mm, in + 2 * c, 2);
        require(std::isfinite(got) && got >= 0 && got <= 65.536f && std::abs(got - mm * 0.001f) <= 1e-6f);
      } else {
        float sent;
        std::memcpy(&sent, in + 4 * c, 4);
        if (std::isfinite(sent)) require(std::memcmp(&got, &sent, 4) == 0);
        else require(got == 0.0f);  // NaN and ±Inf (REP 117) are missing depth, as 16UC1's 0
      }
    }
  }
}

// CameraInfo: what is accepted is a usable pinhole camera of the message's size, from its K.
inline void check_camera_info(const camera::CameraInfoView& m) {
  calib::CameraIntrinsics k;
  const std::string why = camera::intrinsics_from_camera_info(m, k);
  if (!why.empty()) return;
  require(m.k && k.width == int(m.width) && k.height == int(m.height) && k.width > 0 && k.height > 0);
  require(k.fx == m.k[0] && k.fy == m.k[4] && k.cx == m.k[2] && k.cy == m.k[5]);
  require(std::isfinite(k.fx) && k.fx > 0 && std::isfinite(k.fy) && k.fy > 0 && std::isfinite(k.cx) &&
          std::isfinite(k.cy));
  require(m.binning_x <= 1 && m.binning_y <= 1);
  for (double d : k.distortion) require(std::isfinite(d));
}

}  // namespace grconv::fuzz
