#pragma once
// Received samples are used only when they are newer than the newest one already used from that topic.
// DDS de-duplicates within one writer, but a second writer (a restarted or stray publisher, a bridge or a
// recorder replaying a topic) can deliver a duplicate or an older sample after a newer one; acting on it
// would move the arm towards a scene or a joint reading that is no longer true. The order is the
// sample's own header stamp (capture time for grasps, measurement time for joint states), which survives
// the publisher restarting. A stamp from the future blocks older samples until time catches up: the
// watchdog then holds the arm, the safe side.
#include <cstdint>

namespace grconv::dds {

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
  uint64_t ignored() const { return ignored_; }

 private:
  int64_t newest_ns_ = 0;
  bool have_ = false;
  uint64_t ignored_ = 0;
};

}  // namespace grconv::dds
