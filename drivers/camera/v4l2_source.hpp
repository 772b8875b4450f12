#pragma once
// A V4L2 colour camera (/dev/videoN): memory-mapped streaming, YUYV, MJPEG, RGB24 or BGR24 converted to
// RGB. Colour only: frames carry an empty depth image, so it serves RGB-only models (n = 3). Frames flagged
// as errored by the driver or that fail to decode are counted as corrupt and skipped. Built on every Linux
// system (the kernel header is always there); opening fails with a clear message when no device exists.
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/intrinsics_lookup.hpp"

namespace grconv::camera {

struct V4l2Format {
  int width = 640, height = 480;
};

class V4l2Source final : public FrameSource {
 public:
  // device: "/dev/video0" or "/dev/video0@1280x720".
  V4l2Source(const std::string& device, const SourceOptions& options);
  ~V4l2Source() override;

  std::string describe() const override;
  bool next(Frame& frame) override;
  bool has_depth() const override { return false; }

 private:
  struct Buffer {
    void* data = nullptr;
    size_t length = 0;
  };
  void close_device();
  bool convert(const Buffer& buffer, size_t bytes, cv::Mat& rgb, std::string& why);

  std::string device_;
  int fd_ = -1;
  V4l2Format format_;
  uint32_t pixel_format_ = 0;
  uint32_t bytes_per_line_ = 0;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  calib::CameraIntrinsics intrinsics_;
  std::string intrinsics_origin_;
  cv::Mat bgr_;  // MJPEG decode scratch
};

}  // namespace grconv::camera
