#pragma once
// What the sources of a camera driver's image topics (ros2:, ros1:) share: the colour/depth pairer, its drops and
// rejections in the source's counters, the camera stamp as the frame's capture time, and "waiting" once the
// stream stops.
#include <atomic>

#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/image_topics.hpp"

namespace grconv::camera {

class PairingSource : public FrameSource {
 public:
  explicit PairingSource(const SourceOptions& options);
  // Until the first pair, and whenever none came for 1 s (or 3 frame periods when longer).
  bool waiting() const override;

 protected:
  // Every drop or rejection since the last call, into the counters (logged, throttled: log_problem).
  void account();
  // Moves the ready pair into `frame` and delivers it, stamped with the camera's time.
  void deliver_pair(Frame& frame);

  RgbdPairer pairer_;

 private:
  uint64_t accounted_dropped_ = 0, accounted_rejected_ = 0;
  std::atomic<int64_t> last_delivery_mono_ns_{0}, period_ns_{0};
};

}  // namespace grconv::camera
