#pragma once
// One V4L2 capture stream (/dev/videoN): open, negotiate a pixel format and size, memory-mapped buffers,
// streaming, dequeue and requeue. The colour and the depth node of a camera are each one of these. Opening
// fails with a grconv::Error that names the device (no V4L2 on the platform, no such node, no capture).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace grconv::camera {

constexpr uint32_t v4l2_fourcc_code(char a, char b, char c, char d) {
  return uint32_t(uint8_t(a)) | uint32_t(uint8_t(b)) << 8 | uint32_t(uint8_t(c)) << 16 | uint32_t(uint8_t(d)) << 24;
}
inline constexpr uint32_t kFourccYuyv = v4l2_fourcc_code('Y', 'U', 'Y', 'V');
inline constexpr uint32_t kFourccMjpeg = v4l2_fourcc_code('M', 'J', 'P', 'G');
inline constexpr uint32_t kFourccRgb24 = v4l2_fourcc_code('R', 'G', 'B', '3');
inline constexpr uint32_t kFourccBgr24 = v4l2_fourcc_code('B', 'G', 'R', '3');
inline constexpr uint32_t kFourccZ16 = v4l2_fourcc_code('Z', '1', '6', ' ');  // 16-bit little-endian depth units
std::string fourcc_text(uint32_t code);

// "DEVICE" or "DEVICE@WIDTHxHEIGHT" (640x480 when not given).
struct V4l2DeviceSpec {
  std::string device;
  int width = 640, height = 480;
};
// The argument of a v4l2: source: "COLOUR[@WxH]" or "COLOUR[@WxH]+DEPTH[@WxH]"; "" is /dev/video0.
struct V4l2SourceSpec {
  V4l2DeviceSpec colour;
  std::optional<V4l2DeviceSpec> depth;
};
V4l2DeviceSpec parse_v4l2_device(const std::string& text);  // throws grconv::Error
V4l2SourceSpec parse_v4l2_source(const std::string& arg);   // throws grconv::Error

class V4l2Stream {
 public:
  struct Buffer {
    const uint8_t* data = nullptr;
    size_t bytes = 0;           // bytes the driver filled
    bool damaged = false;       // the driver flagged the frame as errored
    int64_t stamp_mono_ns = 0;  // the driver's CLOCK_MONOTONIC capture stamp; 0 when it gives none
    uint32_t index = 0;
  };

  // Takes the first of `formats` (in order of preference) the device accepts at the requested size (the driver
  // may adjust the size: width()/height() say what it delivers). rate_hz > 0 is asked of the device.
  V4l2Stream(const V4l2DeviceSpec& spec, const std::vector<uint32_t>& formats, double rate_hz);
  ~V4l2Stream();
  V4l2Stream(const V4l2Stream&) = delete;
  V4l2Stream& operator=(const V4l2Stream&) = delete;

  // The next filled buffer; false when none is ready yet (poll fd() for one). Hand it back with requeue().
  bool dequeue(Buffer& buffer);
  void requeue(const Buffer& buffer);

  int fd() const { return fd_; }
  const std::string& device() const { return device_; }
  int width() const { return width_; }
  int height() const { return height_; }
  uint32_t pixel_format() const { return pixel_format_; }
  uint32_t bytes_per_line() const { return bytes_per_line_; }
  // The frame period the device reports it runs at; 0 when it does not say.
  int64_t frame_period_ns() const { return frame_period_ns_; }
  std::string describe() const;  // "/dev/video0 (640x480 YUYV)"

 private:
  struct Mapping {
    void* data = nullptr;
    size_t length = 0;
  };
  void close_device();

  std::string device_;
  int fd_ = -1;
  int width_ = 0, height_ = 0;
  uint32_t pixel_format_ = 0, bytes_per_line_ = 0;
  int64_t frame_period_ns_ = 0;
  std::vector<Mapping> mappings_;
  bool streaming_ = false;
};

}  // namespace grconv::camera
