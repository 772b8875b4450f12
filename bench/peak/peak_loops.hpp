#pragma once
// Per-ISA peak loops (internal to bench/peak). Each returns the operations it performed.
#include <cstdint>
#include <span>

namespace grconv::bench::detail {

uint64_t peak_vnni_zmm(uint64_t blocks);     // peak_avx512vnni.cpp
uint64_t peak_fma_zmm(uint64_t blocks);      // peak_avx512vnni.cpp
uint64_t peak_vnni_ymm(uint64_t blocks);     // peak_avxvnni.cpp
uint64_t peak_maddubs_ymm(uint64_t blocks);  // peak_avx2.cpp
uint64_t peak_fma_ymm(uint64_t blocks);      // peak_avx2.cpp

// The lanes' sum modulo 2^32 (what keeps the chains' results alive): the chains wrap around by design, so a
// signed sum would overflow, which is undefined behaviour.
inline int32_t wrapping_lane_sum(std::span<const int32_t> lanes) {
  uint32_t sum = 0;
  for (int32_t x : lanes) sum += uint32_t(x);
  return int32_t(sum);  // modular since C++20
}

}  // namespace grconv::bench::detail
