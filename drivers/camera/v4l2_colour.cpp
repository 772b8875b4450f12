#include "drivers/camera/v4l2_colour.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::camera {
namespace {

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
        if (w % 2) return "YUYV frame of odd width " + std::to_string(w);  // pixels come in pairs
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
        int header_w = 0, header_h = 0;
        if (std::string why = jpeg_size(data, bytes, header_w, header_h); !why.empty()) return why;
        if (header_w != w || header_h != h)
          return "MJPEG frame is " + size_text(header_w, header_h) + ", the stream is " + size_text(w, h);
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
