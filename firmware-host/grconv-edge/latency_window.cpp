#include "grconv-edge/latency_window.hpp"

#include <algorithm>
#include <cmath>

#include "model/base/error.hpp"

namespace grconv::edge {

LatencyWindow::LatencyWindow(size_t capacity) : ring_(capacity) {
  if (capacity == 0) throw Error("LatencyWindow: capacity must be positive");
  scratch_.reserve(capacity);
}

void LatencyWindow::add(const msg::StageLatency& latency) {
  std::lock_guard lock(mutex_);
  ring_[next_] = latency;
  next_ = (next_ + 1) % ring_.size();
  size_ = std::min(size_ + 1, ring_.size());
}

size_t LatencyWindow::size() const {
  std::lock_guard lock(mutex_);
  return size_;
}

float percentile(std::vector<float>& values, double p) {
  if (values.empty()) return 0;
  // Nearest rank: the smallest value with at least p % of the values at or below it.
  const double rank = std::ceil(p / 100.0 * double(values.size()));
  const size_t k = size_t(std::clamp(rank, 1.0, double(values.size()))) - 1;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}

LatencyWindow::Summary LatencyWindow::summary() const {
  std::lock_guard lock(mutex_);
  Summary s;
  s.frames = size_;
  float msg::StageLatency::*fields[] = {&msg::StageLatency::queue_ms,     &msg::StageLatency::preprocess_ms,
                                        &msg::StageLatency::network_ms,   &msg::StageLatency::decode_ms,
                                        &msg::StageLatency::deproject_ms, &msg::StageLatency::total_ms};
  for (auto field : fields) {
    scratch_.clear();
    for (size_t i = 0; i < size_; ++i) scratch_.push_back(ring_[i].*field);
    s.p50.*field = percentile(scratch_, 50);
    s.p90.*field = percentile(scratch_, 90);
    s.p99.*field = percentile(scratch_, 99);
    s.max.*field = percentile(scratch_, 100);
  }
  return s;
}

}  // namespace grconv::edge
