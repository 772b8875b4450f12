#pragma once
// Paces a source at a fixed rate on an absolute schedule (t0 + k/rate), so the rate does not drift with
// the time each frame takes; a source that falls more than a period behind restarts the schedule instead
// of bursting. interrupt() wakes a waiting thread at once (shutdown).
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace grconv::camera {

class Pacer {
 public:
  explicit Pacer(double rate_hz);  // rate_hz <= 0: no pacing (as fast as the source can go)

  // Sleeps until the next tick; false when interrupted.
  bool wait_next();
  void interrupt();
  bool interrupted() const;
  double rate_hz() const { return rate_hz_; }

 private:
  using Clock = std::chrono::steady_clock;
  double rate_hz_;
  Clock::duration period_{};
  Clock::time_point next_{};
  bool started_ = false;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool interrupted_ = false;
};

}  // namespace grconv::camera
