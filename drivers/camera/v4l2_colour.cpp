#include "drivers/camera/v4l2_colour.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::camera {
namespace {

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string short_buffer(size_t bytes, size_t needed) {
  return "short frame (" + std::to_string(bytes) + " bytes, " + std::to_string(needed) + " needed)";
}

}  // namespace

size_t jpeg_end(const uint8_t* data, size_t bytes) {
  if (bytes < 4 || data[0] != 0xFF || data[1] != 0xD8) return 0;
  size_t end = bytes;
  while (end > 2 && data[end - 1] == 0) --end;
  if (end < 4 || data[end - 2] != 0xFF || data[end - 1] != 0xD9) return 0;
  return end;
}

std::string v4l2_colour_to_rgb(const V4l2ColourFormat& f, const uint8_t* data, size_t bytes, cv::Mat& rgb,
                               cv::Mat& bgr) {
  if (bytes == 0 || data == nullptr) return "empty frame (0 bytes)";
  if (f.width < 1 || f.height < 1) return "stream size " + size_text(f.width, f.height) + " is empty";
  const int w = f.width, h = f.height;
  auto* pixels = const_cast<uint8_t*>(data);  // read-only views: cv::Mat has no const constructor
  try {
    switch (f.fourcc) {
      case kFourccYuyv: {
        const size_t stride = f.bytes_per_line ? f.bytes_per_line : size_t(w) * 2;
        if (stride < size_t(w) * 2) return "bytes per line " + std::to_string(stride) + " shorter than a row";
        if (bytes < stride * size_t(h - 1) + size_t(w) * 2) return short_buffer(bytes, stride * size_t(h));
        cv::cvtColor(cv::Mat(h, w, CV_8UC2, pixels, stride), rgb, cv::COLOR_YUV2RGB_YUYV);
        return "";
      }
      case kFourccRgb24:
      case kFourccBgr24: {
        const size_t stride = f.bytes_per_line ? f.bytes_per_line : size_t(w) * 3;
        if (stride < size_t(w) * 3) return "bytes per line " + std::to_string(stride) + " shorter than a row";
        if (bytes < stride * size_t(h - 1) + size_t(w) * 3) return short_buffer(bytes, stride * size_t(h));
        const cv::Mat view(h, w, CV_8UC3, pixels, stride);
        if (f.fourcc == kFourccRgb24) view.copyTo(rgb);
        else cv::cvtColor(view, rgb, cv::COLOR_BGR2RGB);
        return "";
      }
      case kFourccMjpeg: {
        // libjpeg fills a cut-short image with grey rows and only warns: the end marker is the check.
        const size_t end = jpeg_end(data, bytes);
        if (end == 0) return "MJPEG frame cut short (" + std::to_string(bytes) + " bytes, no JPEG end marker)";
        bgr = cv::imdecode(cv::Mat(1, int(end), CV_8UC1, pixels), cv::IMREAD_COLOR);
        if (bgr.empty()) return "MJPEG frame does not decode";
        if (bgr.cols != w || bgr.rows != h)
          return "MJPEG frame decodes to " + size_text(bgr.cols, bgr.rows) + ", the stream is " + size_text(w, h);
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        return "";
      }
      default: return "pixel format " + fourcc_text(f.fourcc) + " is not a colour format this source converts";
    }
  } catch (const cv::Exception& e) {
    return std::string("frame does not convert: ") + e.what();
  }
}

}  // namespace grconv::camera
