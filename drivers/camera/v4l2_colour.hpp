#pragma once
// A V4L2 colour node's buffer (YUYV, MJPEG, RGB24, BGR24) as an RGB image of the stream's size, or why the
// buffer is not a frame: empty or short, an odd YUYV width or a row stride short of a row, a JPEG that is cut
// short (no end-of-image marker), whose frame header gives another size than the stream's (checked before
// decoding: cv::imdecode allocates what a header claims), that does not decode, or decodes to another size.
// Separate from the stream so that tests and fuzzers run it without a device.
#include <cstddef>
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace grconv::camera {

struct V4l2ColourFormat {
  uint32_t fourcc = 0;  // kFourccYuyv, kFourccMjpeg, kFourccRgb24 or kFourccBgr24 (v4l2_stream.hpp)
  int width = 0, height = 0;
  uint32_t bytes_per_line = 0;  // 0: width × bytes per pixel (MJPEG has none)
};

// `bytes` of `data` the driver filled → `rgb` (CV_8UC3, R G B, width × height; reused). `bgr` is the MJPEG
// decoder's scratch. Returns "" or why the buffer cannot be used; never throws.
std::string v4l2_colour_to_rgb(const V4l2ColourFormat& format, const uint8_t* data, size_t bytes, cv::Mat& rgb,
                               cv::Mat& bgr);

// Where a JPEG's data ends: the offset just past its end-of-image marker (FF D9), trailing zero padding (some
// drivers fill the buffer) allowed; 0 when the buffer does not start with a start-of-image marker (FF D8) or
// has no end marker at its end (the frame was cut short).
size_t jpeg_end(const uint8_t* data, size_t bytes);

}  // namespace grconv::camera
