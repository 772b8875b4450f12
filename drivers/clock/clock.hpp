#pragma once
// The two clocks the drivers stamp with, for every subsystem (cameras, DDS, CAN, robots) without pulling in
// any transport: wall-clock time as DDS and ROS stamp messages (CLOCK_REALTIME) and a monotonic clock for
// latencies (CLOCK_MONOTONIC), both in ns.
#include <time.h>

#include <cstdint>

namespace grconv::clock {

inline int64_t read_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}
inline int64_t wall_ns() { return read_ns(CLOCK_REALTIME); }
inline int64_t monotonic_ns() { return read_ns(CLOCK_MONOTONIC); }

}  // namespace grconv::clock
