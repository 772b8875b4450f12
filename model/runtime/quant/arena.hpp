#pragma once
// Static memory planning (tflite-micro style): every buffer of a frame is known at load with its size and the
// steps during which it is live; the planner packs them into one arena so buffers whose lifetimes overlap never
// share bytes and the others reuse memory. Greedy by size, lowest fitting offset first.
#include <cstddef>
#include <vector>

namespace grconv::quant {

struct ArenaRequest {
  size_t bytes = 0;
  int first_step = 0, last_step = 0;  // live during [first_step, last_step] (inclusive)
};

struct ArenaPlan {
  std::vector<size_t> offsets;  // per request, multiples of `alignment`
  size_t total_bytes = 0;
};

ArenaPlan plan_arena(const std::vector<ArenaRequest>& requests, size_t alignment = 64);

// True when no two requests with overlapping lifetimes overlap in memory (for tests and debug checks).
bool arena_plan_is_valid(const std::vector<ArenaRequest>& requests, const ArenaPlan& plan);

}  // namespace grconv::quant
