#include "drivers/camera/v4l2_stream.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "model/base/error.hpp"

#if __has_include(<linux/videodev2.h>)
#include <linux/videodev2.h>
#define GRCONV_HAVE_V4L2 1
#else
#define GRCONV_HAVE_V4L2 0
#endif

namespace grconv::camera {

std::string fourcc_text(uint32_t f) {
  return {char(f & 0xff), char((f >> 8) & 0xff), char((f >> 16) & 0xff), char((f >> 24) & 0xff)};
}

V4l2DeviceSpec parse_v4l2_device(const std::string& text) {
  V4l2DeviceSpec spec;
  spec.device = text;
  if (const auto at = text.find('@'); at != std::string::npos) {
    spec.device = text.substr(0, at);
    const std::string size = text.substr(at + 1);
    int consumed = 0;
    if (std::sscanf(size.c_str(), "%dx%d%n", &spec.width, &spec.height, &consumed) != 2 ||
        consumed != int(size.size()) || spec.width <= 0 || spec.height <= 0 || spec.width > 16384 ||
        spec.height > 16384)
      throw Error("v4l2 source '" + text + "': expected DEVICE@WIDTHxHEIGHT");
  }
  if (spec.device.empty()) throw Error("v4l2 source '" + text + "': no device (expected /dev/videoN[@WxH])");
  return spec;
}

V4l2SourceSpec parse_v4l2_source(const std::string& arg) {
  V4l2SourceSpec spec;
  const auto plus = arg.find('+');
  if (plus == std::string::npos) {
    spec.colour = parse_v4l2_device(arg.empty() ? "/dev/video0" : arg);
    return spec;
  }
  const std::string colour = arg.substr(0, plus), depth = arg.substr(plus + 1);
  if (colour.empty() || depth.empty() || depth.find('+') != std::string::npos)
    throw Error("v4l2 source '" + arg + "': expected COLOUR_DEVICE[@WxH]+DEPTH_DEVICE[@WxH]");
  spec.colour = parse_v4l2_device(colour);
  spec.depth = parse_v4l2_device(depth);
  if (spec.colour.device == spec.depth->device)
    throw Error("v4l2 source '" + arg + "': colour and depth must be two different devices");
  return spec;
}

#if GRCONV_HAVE_V4L2
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

}  // namespace

V4l2Stream::V4l2Stream(const V4l2DeviceSpec& spec, const std::vector<uint32_t>& formats, double rate_hz)
    : device_(spec.device) {
  fd_ = ::open(device_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw Error("v4l2 " + device_ + ": " + std::strerror(errno));
  try {
    v4l2_capability cap{};
    if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) < 0) throw Error("v4l2 " + device_ + ": not a V4L2 device");
    const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) throw Error("v4l2 " + device_ + ": no video capture");
    if (!(caps & V4L2_CAP_STREAMING)) throw Error("v4l2 " + device_ + ": no streaming I/O");

    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    bool accepted = false;
    std::string names;
    for (uint32_t pf : formats) {
      names += (names.empty() ? "" : ", ") + fourcc_text(pf);
      fmt.fmt.pix.width = uint32_t(spec.width);
      fmt.fmt.pix.height = uint32_t(spec.height);
      fmt.fmt.pix.pixelformat = pf;
      fmt.fmt.pix.field = V4L2_FIELD_NONE;
      if (xioctl(fd_, VIDIOC_S_FMT, &fmt) == 0 && fmt.fmt.pix.pixelformat == pf) {
        accepted = true;
        break;
      }
    }
    if (!accepted) throw Error("v4l2 " + device_ + ": supports none of " + names);
    pixel_format_ = fmt.fmt.pix.pixelformat;
    width_ = int(fmt.fmt.pix.width);
    height_ = int(fmt.fmt.pix.height);
    bytes_per_line_ = fmt.fmt.pix.bytesperline;

    if (rate_hz > 0) {  // ask the device for the rate; it paces the stream itself
      v4l2_streamparm parm{};
      parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      parm.parm.capture.timeperframe.numerator = 1000;
      parm.parm.capture.timeperframe.denominator = uint32_t(rate_hz * 1000);
      xioctl(fd_, VIDIOC_S_PARM, &parm);  // best effort: not every driver supports it
    }
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.denominator > 0)
      frame_period_ns_ = int64_t(parm.parm.capture.timeperframe.numerator) * 1'000'000'000 /
                         int64_t(parm.parm.capture.timeperframe.denominator);

    v4l2_requestbuffers req{};
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count < 2)
      throw Error("v4l2 " + device_ + ": cannot allocate capture buffers");
    mappings_.resize(req.count);
    for (uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = i;
      if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0) throw Error("v4l2 " + device_ + ": VIDIOC_QUERYBUF failed");
      void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
      if (p == MAP_FAILED) throw Error("v4l2 " + device_ + ": mmap failed: " + std::strerror(errno));
      mappings_[i] = {p, buf.length};
      if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) throw Error("v4l2 " + device_ + ": VIDIOC_QBUF failed");
    }
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_, VIDIOC_STREAMON, &type) < 0)
      throw Error("v4l2 " + device_ + ": VIDIOC_STREAMON failed: " + std::strerror(errno));
    streaming_ = true;
  } catch (...) {
    close_device();
    throw;
  }
}

V4l2Stream::~V4l2Stream() { close_device(); }

void V4l2Stream::close_device() {
  if (fd_ < 0) return;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (Mapping& m : mappings_)
    if (m.data) ::munmap(m.data, m.length);
  mappings_.clear();
  ::close(fd_);
  fd_ = -1;
}

bool V4l2Stream::dequeue(Buffer& out) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &buf) < 0) {
    if (errno == EAGAIN) return false;
    throw Error("v4l2 " + device_ + ": VIDIOC_DQBUF: " + std::strerror(errno));
  }
  if (buf.index >= mappings_.size()) throw Error("v4l2 " + device_ + ": the driver returned an unknown buffer");
  out.index = buf.index;
  out.data = static_cast<const uint8_t*>(mappings_[buf.index].data);
  out.bytes = std::min<size_t>(buf.bytesused, mappings_[buf.index].length);
  out.damaged = (buf.flags & V4L2_BUF_FLAG_ERROR) != 0;
  const bool monotonic = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  out.stamp_mono_ns = monotonic ? int64_t(buf.timestamp.tv_sec) * 1'000'000'000 + int64_t(buf.timestamp.tv_usec) * 1000
                                : 0;
  return true;
}

void V4l2Stream::requeue(const Buffer& buffer) {
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  buf.index = buffer.index;
  if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) throw Error("v4l2 " + device_ + ": VIDIOC_QBUF: " + std::strerror(errno));
}

#else  // no V4L2 on this platform

V4l2Stream::V4l2Stream(const V4l2DeviceSpec& spec, const std::vector<uint32_t>&, double) : device_(spec.device) {
  throw Error("v4l2 " + device_ + ": V4L2 is not available on this platform");
}
V4l2Stream::~V4l2Stream() = default;
void V4l2Stream::close_device() {}
bool V4l2Stream::dequeue(Buffer&) { return false; }
void V4l2Stream::requeue(const Buffer&) {}

#endif

std::string V4l2Stream::describe() const {
  return device_ + " (" + std::to_string(width_) + "x" + std::to_string(height_) + " " + fourcc_text(pixel_format_) +
         ")";
}

}  // namespace grconv::camera
