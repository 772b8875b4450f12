#pragma once
// Per-stage latencies of the last N frames and their percentiles, for the status topic. Fixed capacity,
// allocated once: adding a frame never allocates.
#include <cstddef>
#include <mutex>
#include <vector>

#include "drivers/dds/messages.hpp"

namespace grconv::edge {

class LatencyWindow {
 public:
  explicit LatencyWindow(size_t capacity = 128);
  void add(const msg::StageLatency& latency);
  size_t size() const;

  struct Summary {
    size_t frames = 0;
    msg::StageLatency p50, p90, p99, max;
  };
  // Nearest-rank percentiles per stage over the window (zeros when empty).
  Summary summary() const;

 private:
  mutable std::mutex mutex_;
  std::vector<msg::StageLatency> ring_;
  size_t next_ = 0, size_ = 0;
  mutable std::vector<float> scratch_;
};

// Nearest-rank percentile (p in [0, 100]) of `values`, which it reorders. 0 when empty.
float percentile(std::vector<float>& values, double p);

}  // namespace grconv::edge
