#include "drivers/camera/pairing_source.hpp"

#include <algorithm>

#include "drivers/clock/clock.hpp"

namespace grconv::camera {

PairingSource::PairingSource(const SourceOptions& options)
    : FrameSource(options), pairer_(options.rate_hz, options.crop, options.crop_size) {}

bool PairingSource::waiting() const {
  if (delivered() == 0) return true;
  const int64_t silence = std::max<int64_t>(1'000'000'000, 3 * period_ns_.load());
  return clock::monotonic_ns() - last_delivery_mono_ns_.load() > silence;
}

void PairingSource::account() {
  const RgbdPairer::Counts& c = pairer_.counts();
  const uint64_t dropped = c.unpaired + c.out_of_order;
  for (; accounted_dropped_ < dropped; ++accounted_dropped_) count_problem(true, pairer_.last_problem(), true);
  for (; accounted_rejected_ < c.rejected; ++accounted_rejected_) count_problem(false, pairer_.last_problem(), true);
}

void PairingSource::deliver_pair(Frame& frame) {
  pairer_.take_pair(frame);
  const int64_t stamp = frame.capture_wall_ns;
  deliver(frame);  // stamps reception; the camera's stamp is the frame's capture time
  const int64_t age = frame.capture_wall_ns - stamp;
  frame.capture_wall_ns = stamp;
  // Latencies count from the camera's stamp when its clock is ours (within 10 s), else from reception.
  if (age >= 0 && age < 10'000'000'000) frame.capture_mono_ns -= age;
  last_delivery_mono_ns_ = clock::monotonic_ns();
  period_ns_ = pairer_.period_ns();
}

}  // namespace grconv::camera
