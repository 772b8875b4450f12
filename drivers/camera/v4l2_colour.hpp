#pragma once
// A V4L2 colour node's buffer as RGB, apart from the capture itself so that any bytes can be decoded without a
// device (fuzz/fuzz_v4l2_frames.cpp): YUYV, MJPEG, RGB24 and BGR24.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace grconv::camera {

// `bytes` filled bytes of a `fourcc` frame of the stream's width x height (rows bytes_per_line apart, 0: packed)
// → CV_8UC3 RGB. `bgr` is the MJPEG decode's scratch; both are reused. Returns "" or why the frame cannot be used:
// a buffer short of the frame, a row stride short of a row, an odd YUYV width, or an MJPEG buffer that is not a
// JPEG of the stream's size (checked in its frame header before decoding, so that it costs no more memory).
std::string v4l2_colour_to_rgb(uint32_t fourcc, const uint8_t* data, size_t bytes, int width, int height,
                               uint32_t bytes_per_line, cv::Mat& bgr, cv::Mat& rgb);

}  // namespace grconv::camera
