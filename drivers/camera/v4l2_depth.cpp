#include "drivers/camera/v4l2_depth.hpp"

#include "calib/calib_file.hpp"
#include "model/base/error.hpp"

namespace grconv::camera {

std::string z16_to_metres(const uint8_t* data, size_t bytes, int width, int height, size_t bytes_per_line, double scale,
                          cv::Mat& metres) {
  if (width <= 0 || height <= 0) return "no frame size";
  if (!(scale > 0)) return "depth scale must be positive";
  const size_t stride = bytes_per_line ? bytes_per_line : size_t(width) * 2;
  if (stride < size_t(width) * 2) return "row stride " + std::to_string(stride) + " is shorter than a row";
  const size_t needed = stride * size_t(height - 1) + size_t(width) * 2;
  if (data == nullptr || bytes < needed)
    return "short depth frame (" + std::to_string(bytes) + " bytes, " + std::to_string(needed) + " needed)";
  metres.create(height, width, CV_32FC1);
  const float s = float(scale);
  for (int v = 0; v < height; ++v) {
    const uint8_t* in = data + size_t(v) * stride;
    float* out = metres.ptr<float>(v);
    for (int u = 0; u < width; ++u) out[u] = float(uint16_t(in[2 * u] | in[2 * u + 1] << 8)) * s;  // little-endian
  }
  return "";
}

StampMatch match_stamps(int64_t colour_ns, int64_t depth_ns, int64_t tolerance_ns) {
  const int64_t gap = colour_ns - depth_ns;
  if (gap <= tolerance_ns && gap >= -tolerance_ns) return StampMatch::pair;
  return gap < 0 ? StampMatch::drop_colour : StampMatch::drop_depth;
}

int64_t pairing_tolerance_ns(double rate_hz) {
  const double rate = rate_hz > 0 ? rate_hz : 30.0;
  return int64_t(0.5e9 / rate);
}

DepthToColour read_depth_to_colour(const std::string& path, double depth_scale) {
  const calib::RgbdCalibration c = calib::read_rgbd_calibration(path);
  if (c.depth.has_distortion())
    throw Error(path + ": depth: lens distortion on the depth camera is not supported (its coefficients must be 0)");
  if (!(depth_scale > 0)) throw Error("depth scale must be positive");
  return DepthToColour{c.depth, c.colour, c.colour_T_depth, depth_scale};
}

}  // namespace grconv::camera
