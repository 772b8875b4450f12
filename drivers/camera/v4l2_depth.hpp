#pragma once
// What a camera's separate V4L2 depth node (a RealSense D4xx's Z16 stream) needs beyond the stream itself:
// its buffers as metres, which colour and depth frames form a pair, and the calibration that aligns them.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "drivers/camera/depth_alignment.hpp"

namespace grconv::camera {

// A Z16 buffer (16-bit little-endian depth units; rows bytes_per_line apart, 0: width * 2) → CV_32FC1 metres
// (units × scale; 0 stays 0, no depth). `metres` is reused. Returns "" or why the buffer cannot be used.
std::string z16_to_metres(const uint8_t* data, size_t bytes, int width, int height, size_t bytes_per_line, double scale,
                          cv::Mat& metres);

// The two streams run on their own clocks' phase: the latest colour and depth frame pair when their capture
// stamps are within `tolerance_ns`; otherwise the older one can no longer pair and is dropped.
enum class StampMatch { pair, drop_colour, drop_depth };
StampMatch match_stamps(int64_t colour_ns, int64_t depth_ns, int64_t tolerance_ns);
// Half a frame period at rate_hz (30 Hz when no rate is set).
int64_t pairing_tolerance_ns(double rate_hz);

// The calibration file (calib::read_rgbd_calibration) as the alignment takes it. Throws grconv::Error naming the
// file, also when the depth camera has lens distortion (D4xx depth is undistorted; the alignment needs that).
DepthToColour read_depth_to_colour(const std::string& path, double depth_scale);

}  // namespace grconv::camera
