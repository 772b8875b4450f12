#include "model/runtime/quant/arena.hpp"

#include <algorithm>
#include <numeric>

namespace grconv::quant {
namespace {

bool lifetimes_overlap(const ArenaRequest& a, const ArenaRequest& b) {
  return a.first_step <= b.last_step && b.first_step <= a.last_step;
}

size_t align_up(size_t n, size_t a) { return (n + a - 1) / a * a; }

}  // namespace

ArenaPlan plan_arena(const std::vector<ArenaRequest>& requests, size_t alignment) {
  ArenaPlan plan;
  plan.offsets.assign(requests.size(), 0);
  std::vector<size_t> order(requests.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return requests[a].bytes > requests[b].bytes; });
  std::vector<size_t> placed;
  for (size_t idx : order) {
    const ArenaRequest& r = requests[idx];
    // Occupied intervals of already placed, simultaneously live buffers, by offset.
    std::vector<std::pair<size_t, size_t>> busy;
    for (size_t p : placed)
      if (lifetimes_overlap(r, requests[p])) busy.emplace_back(plan.offsets[p], plan.offsets[p] + requests[p].bytes);
    std::sort(busy.begin(), busy.end());
    size_t offset = 0;
    for (const auto& [begin, end] : busy) {
      if (offset + r.bytes <= begin) break;
      offset = std::max(offset, align_up(end, alignment));
    }
    plan.offsets[idx] = offset;
    plan.total_bytes = std::max(plan.total_bytes, align_up(offset + r.bytes, alignment));
    placed.push_back(idx);
  }
  return plan;
}

bool arena_plan_is_valid(const std::vector<ArenaRequest>& requests, const ArenaPlan& plan) {
  if (plan.offsets.size() != requests.size()) return false;
  for (size_t i = 0; i < requests.size(); ++i) {
    if (plan.offsets[i] + requests[i].bytes > plan.total_bytes) return false;
    for (size_t j = i + 1; j < requests.size(); ++j) {
      if (!lifetimes_overlap(requests[i], requests[j])) continue;
      const size_t a0 = plan.offsets[i], a1 = a0 + requests[i].bytes;
      const size_t b0 = plan.offsets[j], b1 = b0 + requests[j].bytes;
      if (a0 < b1 && b0 < a1 && requests[i].bytes && requests[j].bytes) return false;
    }
  }
  return true;
}

}  // namespace grconv::quant
