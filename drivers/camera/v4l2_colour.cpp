#include "drivers/camera/v4l2_colour.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::camera {
namespace {
std::string stride_problem(size_t stride, size_t row) {
  return "row stride " + std::to_string(stride) + " is shorter than a row of " + std::to_string(row) + " bytes";
}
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
      bgr = cv::imdecode(cv::Mat(1, int(bytes), CV_8UC1, pixels), cv::IMREAD_COLOR);
      if (bgr.empty()) return "MJPEG frame does not decode";
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      return "";
    }
    default: return "pixel format " + fourcc_text(fourcc) + " is not a colour format";
  }
  return "short frame (" + std::to_string(bytes) + " bytes)";
}

}  // namespace grconv::camera
