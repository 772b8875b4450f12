#include "drivers/camera/pacer.hpp"

#include "model/base/error.hpp"

namespace grconv::camera {

Pacer::Pacer(double rate_hz) : rate_hz_(rate_hz) {
  if (!(rate_hz_ >= 0) || rate_hz_ > 10000)
    throw Error("frame rate " + std::to_string(rate_hz) + " Hz: expected 0 .. 10000");
  if (rate_hz_ > 0)
    period_ = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz_));
}

bool Pacer::wait_next() {
  std::unique_lock lock(mutex_);
  if (interrupted_) return false;
  if (rate_hz_ <= 0) return true;
  const auto now = Clock::now();
  if (!started_) {
    started_ = true;
    next_ = now;  // the first frame is due at once
  } else {
    next_ += period_;
    if (next_ + period_ < now) next_ = now;  // fell behind by more than a period: restart the schedule
  }
  cv_.wait_until(lock, next_, [this] { return interrupted_; });
  return !interrupted_;
}

void Pacer::interrupt() {
  {
    std::lock_guard lock(mutex_);
    interrupted_ = true;
  }
  cv_.notify_all();
}

bool Pacer::interrupted() const {
  std::lock_guard lock(mutex_);
  return interrupted_;
}

}  // namespace grconv::camera
