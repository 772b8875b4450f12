// V4L2 buffers as the edge node's v4l2: source converts them, without a device: the input's first four bytes
// are what the driver negotiated (pixel format: YUYV, MJPEG, RGB24, BGR24 or Z16; width 1-64, height 1-48;
// bytes per line: packed, or up to 8 bytes short of a row to 247 beyond it), the rest is the buffer as the
// driver filled it (any length, empty included). Colour goes through v4l2_colour_to_rgb; Z16 through
// z16_to_metres and then the alignment to a colour camera (align_depth_to_colour), as for a D4xx depth node.
// Checks: a converted colour frame is RGB of the stream's size (MJPEG too), pixel for pixel for the
// RGB formats; depth is finite metres in [0, 65.535 * scale]; aligned depth is finite, non-negative, of the
// colour size; a refusal says why; nothing escapes (OpenCV's asserts included).
#include <cmath>

#include <opencv2/core.hpp>

#include "drivers/camera/depth_alignment.hpp"
#include "drivers/camera/v4l2_colour.hpp"
#include "drivers/camera/v4l2_depth.hpp"
#include "drivers/camera/v4l2_stream.hpp"
#include "fuzz/camera_checks.hpp"

using namespace grconv;
using fuzz::require;

namespace {

constexpr double kScale = 0.001;  // a D4xx's depth unit

camera::DepthToColour calibration(int depth_width, int depth_height) {
  camera::DepthToColour c;
  c.depth = {depth_width, depth_height, 40.0, 40.0, depth_width / 2.0, depth_height / 2.0, {}};
  c.colour = {32, 24, 30.0, 30.0, 16.0, 12.0, {0.05, -0.01, 0.001, 0.0, 0.0}};
  c.colour_T_depth.translation() << 0.015, 0.0, 0.0;
  c.depth_scale = kScale;
  return c;
}

void colour(uint32_t fourcc, const uint8_t* data, size_t bytes, int w, int h, uint32_t bytes_per_line) {
  static cv::Mat bgr, rgb;
  const std::string why = camera::v4l2_colour_to_rgb({fourcc, w, h, bytes_per_line}, data, bytes, rgb, bgr);
  if (!why.empty()) return;
  require(rgb.type() == CV_8UC3 && !rgb.empty());
  require(rgb.cols == w && rgb.rows == h);
  if (fourcc == camera::kFourccYuyv || fourcc == camera::kFourccMjpeg) return;  // pixels of their own coding
  const size_t stride = bytes_per_line ? bytes_per_line : size_t(w) * 3;
  const bool swap = fourcc == camera::kFourccBgr24;
  for (const int r : {0, h - 1}) {
    for (const int c : {0, w - 1}) {
      const uint8_t* in = data + size_t(r) * stride + size_t(c) * 3;
      const uint8_t* out = rgb.ptr<uint8_t>(r) + size_t(c) * 3;
      require(out[0] == (swap ? in[2] : in[0]) && out[1] == in[1] && out[2] == (swap ? in[0] : in[2]));
    }
  }
}

void depth(const uint8_t* data, size_t bytes, int w, int h, uint32_t bytes_per_line) {
  static cv::Mat metres, aligned;
  const std::string why = camera::z16_to_metres(data, bytes, w, h, bytes_per_line, kScale, metres);
  if (!why.empty()) return;
  require(metres.type() == CV_32FC1 && metres.cols == w && metres.rows == h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const float z = metres.at<float>(r, c);
      require(std::isfinite(z) && z >= 0 && z <= float(65535 * kScale) * 1.0001f);
    }
  camera::align_depth_to_colour(metres, calibration(w, h), aligned);
  require(aligned.type() == CV_32FC1 && aligned.cols == 32 && aligned.rows == 24);
  for (int r = 0; r < aligned.rows; ++r)
    for (int c = 0; c < aligned.cols; ++c)
      require(std::isfinite(aligned.at<float>(r, c)) && aligned.at<float>(r, c) >= 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  constexpr uint32_t kFormats[] = {camera::kFourccYuyv, camera::kFourccMjpeg, camera::kFourccRgb24,
                                   camera::kFourccBgr24, camera::kFourccZ16};
  const uint32_t fourcc = kFormats[data[0] % 5];
  const int w = 1 + data[1] % 64, h = 1 + data[2] % 48;
  const int bytes_per_pixel = fourcc == camera::kFourccRgb24 || fourcc == camera::kFourccBgr24 ? 3 : 2;
  const uint32_t bytes_per_line = data[3] == 0 ? 0 : uint32_t(w * bytes_per_pixel + data[3] - 9);
  const uint8_t* buffer = size > 4 ? data + 4 : nullptr;  // an empty buffer, as a driver may hand one back
  const size_t bytes = size - 4;
  if (fourcc == camera::kFourccZ16) depth(buffer, bytes, w, h, bytes_per_line);
  else colour(fourcc, buffer, bytes, w, h, bytes_per_line);
  return 0;
}
