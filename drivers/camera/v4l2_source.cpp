#include "drivers/camera/v4l2_source.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "drivers/camera/intrinsics_lookup.hpp"
#include "drivers/camera/v4l2_colour.hpp"
#include "drivers/camera/v4l2_depth.hpp"
#include "drivers/clock/clock.hpp"
#include "model/base/error.hpp"

namespace grconv::camera {

namespace {
std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

V4l2Source::V4l2Source(const std::string& spec_text, const SourceOptions& options) : FrameSource(options) {
  const V4l2SourceSpec spec = parse_v4l2_source(spec_text);
  if (spec.depth && options_.depth_calibration_path.empty())
    throw Error("v4l2 source '" + spec_text +
                "': a separate depth device needs --depth-calibration FILE (both cameras' intrinsics and the "
                "depth-to-colour extrinsics; see docs/edge.md)");
  colour_ = std::make_unique<V4l2Stream>(spec.colour,
                                         std::vector<uint32_t>{kFourccYuyv, kFourccMjpeg, kFourccRgb24, kFourccBgr24},
                                         options_.rate_hz);
  const int w = colour_->width(), h = colour_->height();
  if (spec.depth) {
    depth_ = std::make_unique<V4l2Stream>(*spec.depth, std::vector<uint32_t>{kFourccZ16}, options_.rate_hz);
    const std::string& path = options_.depth_calibration_path;
    calibration_ = read_depth_to_colour(path, options_.depth_scale);
    if (calibration_.colour.width != w || calibration_.colour.height != h)
      throw Error(path + ": colour intrinsics are for " +
                  size_text(calibration_.colour.width, calibration_.colour.height) + " but " + colour_->device() +
                  " delivers " + size_text(w, h));
    if (calibration_.depth.width != depth_->width() || calibration_.depth.height != depth_->height())
      throw Error(path + ": depth intrinsics are for " +
                  size_text(calibration_.depth.width, calibration_.depth.height) + " but " + depth_->device() +
                  " delivers " + size_text(depth_->width(), depth_->height()));
    intrinsics_ = calibration_.colour;
    intrinsics_origin_ = path;
    if (!options_.intrinsics_path.empty())
      options_.log("v4l2: colour intrinsics from " + path + ", not from --intrinsics");
    // Half the slower stream's period: the true partner is always nearer than that, the neighbours never.
    const int64_t period = std::max(colour_->frame_period_ns(), depth_->frame_period_ns());
    tolerance_ns_ = period > 0 ? period / 2 : pairing_tolerance_ns(options_.rate_hz);
  } else {
    const IntrinsicsChoice choice = find_intrinsics(options_.intrinsics_path, "", NominalCamera::generic);
    intrinsics_ = choice.known ? *choice.known : nominal_intrinsics(NominalCamera::generic, w, h);
    if (intrinsics_.width != w || intrinsics_.height != h)
      throw Error("v4l2 " + colour_->device() + ": intrinsics are for " +
                  size_text(intrinsics_.width, intrinsics_.height) + " but the device delivers " + size_text(w, h));
    intrinsics_origin_ = choice.origin;
  }
  options_.log(describe() + ": intrinsics from " + intrinsics_origin_);
}

V4l2Source::~V4l2Source() = default;

std::string V4l2Source::describe() const {
  std::string d = "v4l2:" + colour_->describe();
  if (depth_) d += " + " + depth_->describe() + ", aligned to colour";
  return d;
}

bool V4l2Source::convert(const V4l2Stream::Buffer& buffer, cv::Mat& rgb, std::string& why) {
  why = v4l2_colour_to_rgb(colour_->pixel_format(), buffer.data, buffer.bytes, colour_->width(), colour_->height(),
                           colour_->bytes_per_line(), bgr_, rgb);
  return why.empty();
}

void V4l2Source::take_colour() {
  V4l2Stream::Buffer b;
  if (!colour_->dequeue(b)) return;
  std::string why;
  bool ok = false;
  if (b.damaged) why = "the driver flagged the frame as damaged";
  else ok = convert(b, scratch_, why);
  colour_->requeue(b);
  if (!ok) {
    report_corrupt(colour_->device(), why);
    return;
  }
  if (colour_pending_.present)  // only with depth: a colour-only frame is taken at once
    count_drop("colour frame dropped: no depth frame within " + std::to_string(tolerance_ns_ / 1'000'000) + " ms");
  std::swap(colour_pending_.image, scratch_);
  colour_pending_.driver_stamp = b.stamp_mono_ns > 0;
  colour_pending_.stamp_mono_ns = b.stamp_mono_ns > 0 ? b.stamp_mono_ns : clock::monotonic_ns();
  colour_pending_.present = true;
}

void V4l2Source::take_depth() {
  V4l2Stream::Buffer b;
  if (!depth_->dequeue(b)) return;
  std::string why = b.damaged ? "the driver flagged the frame as damaged" : "";
  if (why.empty())
    why = z16_to_metres(b.data, b.bytes, depth_->width(), depth_->height(), depth_->bytes_per_line(),
                        options_.depth_scale, depth_scratch_);
  depth_->requeue(b);
  if (!why.empty()) {
    report_corrupt(depth_->device(), why);
    return;
  }
  if (depth_pending_.present)
    count_drop("depth frame dropped: no colour frame within " + std::to_string(tolerance_ns_ / 1'000'000) + " ms");
  std::swap(depth_pending_.image, depth_scratch_);
  depth_pending_.driver_stamp = b.stamp_mono_ns > 0;
  depth_pending_.stamp_mono_ns = b.stamp_mono_ns > 0 ? b.stamp_mono_ns : clock::monotonic_ns();
  depth_pending_.present = true;
}

void V4l2Source::count_drop(const std::string& line) {
  count_problem(true, line, drops_logged_ < 20 || drops_logged_ % 100 == 0);
  ++drops_logged_;
}

void V4l2Source::finish(Frame& frame, const Pending& colour) {
  frame.intrinsics = intrinsics_;
  frame.crop = choose_crop(options_.crop, false, colour_->height(), colour_->width(), options_.crop_size, std::nullopt);
  frame.name.clear();
  deliver(frame);
  const int64_t stamp = colour.stamp_mono_ns;
  if (colour.driver_stamp && stamp <= frame.capture_mono_ns) {  // the driver's exposure stamp
    const int64_t age = frame.capture_mono_ns - stamp;
    frame.capture_mono_ns = stamp;
    frame.capture_wall_ns -= age;
  }
}

bool V4l2Source::next(Frame& frame) {
  for (;;) {
    if (limit_reached()) return false;
    pollfd pfd[2] = {{colour_->fd(), POLLIN, 0}, {depth_ ? depth_->fd() : -1, POLLIN, 0}};
    const int r = ::poll(pfd, depth_ ? 2 : 1, 100);  // wake up regularly to notice stop()
    if (pacer_.interrupted()) return false;
    if (r < 0 && errno != EINTR) throw Error("v4l2 " + colour_->device() + ": poll: " + std::strerror(errno));
    if (r <= 0) continue;
    if (pfd[0].revents) take_colour();
    if (depth_ && pfd[1].revents) take_depth();
    if (!colour_pending_.present) continue;
    if (!depth_) {
      std::swap(frame.image.rgb, colour_pending_.image);
      colour_pending_.present = false;
      frame.image.depth.release();
      finish(frame, colour_pending_);
      return true;
    }
    if (!depth_pending_.present) continue;
    switch (match_stamps(colour_pending_.stamp_mono_ns, depth_pending_.stamp_mono_ns, tolerance_ns_)) {
      case StampMatch::drop_colour:
        colour_pending_.present = false;
        count_drop("colour frame dropped: older than the depth frame by more than " +
                   std::to_string(tolerance_ns_ / 1'000'000) + " ms");
        continue;
      case StampMatch::drop_depth:
        depth_pending_.present = false;
        count_drop("depth frame dropped: older than the colour frame by more than " +
                   std::to_string(tolerance_ns_ / 1'000'000) + " ms");
        continue;
      case StampMatch::pair: break;
    }
    colour_pending_.present = depth_pending_.present = false;
    align_depth_to_colour(depth_pending_.image, calibration_, frame.image.depth);
    std::swap(frame.image.rgb, colour_pending_.image);
    if (const std::string why = frame_problem(frame.image, 0, 0, true, options_.crop_size); !why.empty()) {
      report_corrupt(depth_->device(), why);
      continue;
    }
    finish(frame, colour_pending_);
    return true;
  }
}

}  // namespace grconv::camera
