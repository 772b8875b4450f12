#include "drivers/camera/v4l2_colour.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::camera {
namespace {
std::string stride_problem(size_t stride, size_t row) {
  return "row stride " + std::to_string(stride) + " is shorter than a row of " + std::to_string(row) + " bytes";
}

// The image size in a JPEG's frame header (SOFn), read before decoding: cv::imdecode takes any format it knows
// and allocates what the header claims, so only a JPEG of the stream's size may reach it. "" or why not.
std::string jpeg_size(const uint8_t* p, size_t n, int& width, int& height) {
  if (n < 4 || p[0] != 0xff || p[1] != 0xd8) return "MJPEG frame does not start with a JPEG marker";
  size_t at = 2;
  while (at + 4 <= n) {
    if (p[at] != 0xff) return "MJPEG frame has a damaged marker";
    const uint8_t marker = p[at + 1];
    if (marker == 0xff) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xd8 || marker == 0xd9 || marker == 0xda) break;  // no frame header before the scan
    const size_t length = size_t(p[at + 2]) << 8 | p[at + 3];
    const bool frame_header = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (frame_header) {
      if (length < 7 || at + 9 > n) break;
      height = int(p[at + 5]) << 8 | p[at + 6];
      width = int(p[at + 7]) << 8 | p[at + 8];
      return "";
    }
    if (length < 2) return "MJPEG frame has a damaged marker";
    at += 2 + length;
  }
  return "MJPEG frame has no JPEG frame header";
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

std::string v4l2_colour_to_rgb(uint32_t fourcc, const uint8_t* data, size_t bytes, int width, int height,
                               uint32_t bytes_per_line, cv::Mat& bgr, cv::Mat& rgb) {
  if (width <= 0 || height <= 0) return "no frame size";
  auto* pixels = const_cast<uint8_t*>(data);  // read-only views: cv::Mat has no const constructor
  switch (fourcc) {
    case kFourccYuyv: {
      if (width % 2) return "YUYV frame of odd width " + std::to_string(width);  // pixels come in pairs
      const size_t stride = bytes_per_line ? bytes_per_line : size_t(width) * 2;
      if (stride < size_t(width) * 2) return stride_problem(stride, size_t(width) * 2);
      if (!data || bytes < stride * size_t(height)) break;
      cv::cvtColor(cv::Mat(height, width, CV_8UC2, pixels, stride), rgb, cv::COLOR_YUV2RGB_YUYV);
      return "";
    }
    case kFourccRgb24:
    case kFourccBgr24: {
      const size_t stride = bytes_per_line ? bytes_per_line : size_t(width) * 3;
      if (stride < size_t(width) * 3) return stride_problem(stride, size_t(width) * 3);
      if (!data || bytes < stride * size_t(height)) break;
      const cv::Mat view(height, width, CV_8UC3, pixels, stride);
      if (fourcc == kFourccRgb24) view.copyTo(rgb);
      else cv::cvtColor(view, rgb, cv::COLOR_BGR2RGB);
      return "";
    }
    case kFourccMjpeg: {
      if (!data || bytes == 0) break;  // imdecode asserts on an empty buffer
      int w = 0, h = 0;
      if (std::string why = jpeg_size(data, bytes, w, h); !why.empty()) return why;
      if (w != width || h != height)
        return "MJPEG frame is " + size_text(w, h) + ", the stream is " + size_text(width, height);
      bgr = cv::imdecode(cv::Mat(1, int(bytes), CV_8UC1, pixels), cv::IMREAD_COLOR);
      if (bgr.empty()) return "MJPEG frame does not decode";
      if (bgr.cols != width || bgr.rows != height)
        return "MJPEG frame decodes to " + size_text(bgr.cols, bgr.rows) + ", the stream is " +
               size_text(width, height);
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      return "";
    }
    default: return "pixel format " + fourcc_text(fourcc) + " is not a colour format";
  }
  return "short frame (" + std::to_string(bytes) + " bytes)";
}

}  // namespace grconv::camera
