#include "drivers/camera/v4l2_source.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/base/error.hpp"

#if __has_include(<linux/videodev2.h>)
#include <linux/videodev2.h>
#define GRCONV_HAVE_V4L2 1
#else
#define GRCONV_HAVE_V4L2 0
#endif

namespace grconv::camera {

#if GRCONV_HAVE_V4L2
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r == -1 && errno == EINTR);
  return r;
}

std::string fourcc(uint32_t f) {
  return {char(f & 0xff), char((f >> 8) & 0xff), char((f >> 16) & 0xff), char((f >> 24) & 0xff)};
}

}  // namespace

V4l2Source::V4l2Source(const std::string& spec, const SourceOptions& options) : FrameSource(options) {
  device_ = spec;
  if (const auto at = spec.find('@'); at != std::string::npos) {
    device_ = spec.substr(0, at);
    const std::string size = spec.substr(at + 1);
    if (std::sscanf(size.c_str(), "%dx%d", &format_.width, &format_.height) != 2 || format_.width <= 0 ||
        format_.height <= 0)
      throw Error("v4l2 source '" + spec + "': expected DEVICE@WIDTHxHEIGHT");
  }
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
    for (uint32_t pf : {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_BGR24}) {
      fmt.fmt.pix.width = uint32_t(format_.width);
      fmt.fmt.pix.height = uint32_t(format_.height);
      fmt.fmt.pix.pixelformat = pf;
      fmt.fmt.pix.field = V4L2_FIELD_NONE;
      if (xioctl(fd_, VIDIOC_S_FMT, &fmt) == 0 && fmt.fmt.pix.pixelformat == pf) {
        accepted = true;
        break;
      }
    }
    if (!accepted) throw Error("v4l2 " + device_ + ": supports none of YUYV, MJPG, RGB3, BGR3");
    pixel_format_ = fmt.fmt.pix.pixelformat;
    format_.width = int(fmt.fmt.pix.width);
    format_.height = int(fmt.fmt.pix.height);
    bytes_per_line_ = fmt.fmt.pix.bytesperline;

    if (options_.rate_hz > 0) {  // ask the device for the rate; it paces the stream itself
      v4l2_streamparm parm{};
      parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      parm.parm.capture.timeperframe.numerator = 1000;
      parm.parm.capture.timeperframe.denominator = uint32_t(options_.rate_hz * 1000);
      xioctl(fd_, VIDIOC_S_PARM, &parm);  // best effort: not every driver supports it
    }

    v4l2_requestbuffers req{};
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_REQBUFS, &req) < 0 || req.count < 2)
      throw Error("v4l2 " + device_ + ": cannot allocate capture buffers");
    buffers_.resize(req.count);
    for (uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer buf{};
      buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buf.memory = V4L2_MEMORY_MMAP;
      buf.index = i;
      if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) < 0) throw Error("v4l2 " + device_ + ": VIDIOC_QUERYBUF failed");
      void* p = ::mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
      if (p == MAP_FAILED) throw Error("v4l2 " + device_ + ": mmap failed: " + std::strerror(errno));
      buffers_[i] = {p, buf.length};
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
  const IntrinsicsChoice choice = find_intrinsics(options_.intrinsics_path, "", NominalCamera::generic);
  intrinsics_ = choice.known ? *choice.known
                             : nominal_intrinsics(NominalCamera::generic, format_.width, format_.height);
  if (intrinsics_.width != format_.width || intrinsics_.height != format_.height)
    throw Error("v4l2 " + device_ + ": intrinsics are for " + std::to_string(intrinsics_.width) + "x" +
                std::to_string(intrinsics_.height) + " but the device delivers " + std::to_string(format_.width) + "x" +
                std::to_string(format_.height));
  intrinsics_origin_ = choice.origin;
  options_.log(describe() + ": intrinsics from " + intrinsics_origin_);
}

V4l2Source::~V4l2Source() { close_device(); }

void V4l2Source::close_device() {
  if (fd_ < 0) return;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (Buffer& b : buffers_)
    if (b.data) ::munmap(b.data, b.length);
  buffers_.clear();
  ::close(fd_);
  fd_ = -1;
}

std::string V4l2Source::describe() const {
  return "v4l2:" + device_ + " (" + std::to_string(format_.width) + "x" + std::to_string(format_.height) + " " +
         fourcc(pixel_format_) + ")";
}

bool V4l2Source::convert(const Buffer& buffer, size_t bytes, cv::Mat& rgb, std::string& why) {
  const int w = format_.width, h = format_.height;
  auto* data = static_cast<uint8_t*>(buffer.data);
  switch (pixel_format_) {
    case V4L2_PIX_FMT_YUYV: {
      const size_t stride = bytes_per_line_ ? bytes_per_line_ : size_t(w) * 2;
      if (bytes < stride * size_t(h)) break;
      cv::cvtColor(cv::Mat(h, w, CV_8UC2, data, stride), rgb, cv::COLOR_YUV2RGB_YUYV);
      return true;
    }
    case V4L2_PIX_FMT_RGB24:
    case V4L2_PIX_FMT_BGR24: {
      const size_t stride = bytes_per_line_ ? bytes_per_line_ : size_t(w) * 3;
      if (bytes < stride * size_t(h)) break;
      const cv::Mat view(h, w, CV_8UC3, data, stride);
      if (pixel_format_ == V4L2_PIX_FMT_RGB24) view.copyTo(rgb);
      else cv::cvtColor(view, rgb, cv::COLOR_BGR2RGB);
      return true;
    }
    case V4L2_PIX_FMT_MJPEG: {
      bgr_ = cv::imdecode(cv::Mat(1, int(bytes), CV_8UC1, data), cv::IMREAD_COLOR);
      if (bgr_.empty()) {
        why = "MJPEG frame does not decode";
        return false;
      }
      cv::cvtColor(bgr_, rgb, cv::COLOR_BGR2RGB);
      return true;
    }
    default: break;
  }
  why = "short frame (" + std::to_string(bytes) + " bytes)";
  return false;
}

bool V4l2Source::next(Frame& frame) {
  for (;;) {
    if (limit_reached()) return false;
    pollfd pfd{fd_, POLLIN, 0};
    const int r = ::poll(&pfd, 1, 100);  // wake up regularly to notice stop()
    if (pacer_.interrupted()) return false;
    if (r < 0 && errno != EINTR) throw Error("v4l2 " + device_ + ": poll: " + std::strerror(errno));
    if (r <= 0) continue;
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_, VIDIOC_DQBUF, &buf) < 0) {
      if (errno == EAGAIN) continue;
      throw Error("v4l2 " + device_ + ": VIDIOC_DQBUF: " + std::strerror(errno));
    }
    std::string why;
    bool ok = false;
    if (buf.flags & V4L2_BUF_FLAG_ERROR) why = "the driver flagged the frame as damaged";
    else ok = convert(buffers_.at(buf.index), buf.bytesused, frame.image.rgb, why);
    const bool monotonic = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    const int64_t stamp_mono = int64_t(buf.timestamp.tv_sec) * 1'000'000'000 + int64_t(buf.timestamp.tv_usec) * 1000;
    if (xioctl(fd_, VIDIOC_QBUF, &buf) < 0) throw Error("v4l2 " + device_ + ": VIDIOC_QBUF: " + std::strerror(errno));
    if (!ok) {
      report_corrupt(device_, why);
      continue;
    }
    frame.image.depth.release();
    frame.intrinsics = intrinsics_;
    frame.crop = choose_crop(options_.crop, false, format_.height, format_.width, options_.crop_size, std::nullopt);
    frame.name.clear();
    deliver(frame);
    if (monotonic && stamp_mono > 0 && stamp_mono <= frame.capture_mono_ns) {  // the driver's exposure stamp
      const int64_t age = frame.capture_mono_ns - stamp_mono;
      frame.capture_mono_ns = stamp_mono;
      frame.capture_wall_ns -= age;
    }
    return true;
  }
}

#else  // no V4L2 on this platform

V4l2Source::V4l2Source(const std::string& device, const SourceOptions& options) : FrameSource(options) {
  throw Error("v4l2 " + device + ": V4L2 is not available on this platform");
}
V4l2Source::~V4l2Source() = default;
void V4l2Source::close_device() {}
std::string V4l2Source::describe() const { return "v4l2:" + device_; }
bool V4l2Source::convert(const Buffer&, size_t, cv::Mat&, std::string&) { return false; }
bool V4l2Source::next(Frame&) { return false; }

#endif

}  // namespace grconv::camera
