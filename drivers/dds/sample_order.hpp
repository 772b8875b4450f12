#pragma once
// Received samples are used only when they are newer than the newest one already used from their source (the one
// writer dds::WriterLock holds). DDS de-duplicates within one writer, but a writer can still write an older
// stamp (a replay, a clock stepped back); acting on it would move the arm towards a scene or a joint reading that
// is no longer true. The order is the sample's own header stamp (capture time for grasps, measurement time for
// joint states), on its sender's clock: only stamps of one source are compared, so another host's clock offset
// does not matter, and ages are measured on the receiver's own clock at reception (SampleInfo::received_mono_ns).
// A stamp more than kFutureStampTolerance ahead of the receiver's wall clock is refused before it is ordered: a
// sender whose clock is that far off is misconfigured, and one such stamp would block its later samples.
#include <chrono>
#include <cstdint>

namespace grconv::dds {

// Generous against NTP-synchronised hosts (milliseconds apart) and the transport's latency, small against the
// 0.5 s grasp watchdog's scale of things: a source more than this ahead is refused and counted.
inline constexpr std::chrono::nanoseconds kFutureStampTolerance = std::chrono::seconds(1);
inline bool stamped_in_future(int64_t stamp_ns, int64_t receiver_wall_ns) {
  return stamp_ns - receiver_wall_ns > kFutureStampTolerance.count();
}

class NewerOnly {
 public:
  // True when a sample stamped `stamp_ns` is strictly newer than every accepted one.
  bool newer(int64_t stamp_ns) const { return !have_ || stamp_ns > newest_ns_; }
  // Records the sample as used (call after it passed every other check too).
  void accept(int64_t stamp_ns) {
    newest_ns_ = stamp_ns;
    have_ = true;
  }
  // newer() + accept() in one go; counts the refusals.
  bool take(int64_t stamp_ns) {
    if (!newer(stamp_ns)) {
      ++ignored_;
      return false;
    }
    accept(stamp_ns);
    return true;
  }
  void count_ignored() { ++ignored_; }
  // A new source (the held writer was replaced): its stamps are compared among themselves from here on.
  void new_source() { have_ = false; }
  uint64_t ignored() const { return ignored_; }

 private:
  int64_t newest_ns_ = 0;
  bool have_ = false;
  uint64_t ignored_ = 0;
};

}  // namespace grconv::dds
