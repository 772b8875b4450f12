// Peak loop for VEX-encoded vpdpbusd on ymm (AVX-VNNI): 12 independent chains in inline assembly (the 16
// VEX-addressable ymm registers hold 12 accumulators and the 2 sources).
#include <immintrin.h>

#include "bench/peak/peak_loops.hpp"

namespace grconv::bench::detail {
namespace {
volatile int g_sink = 0;
volatile int g_seed = 1;
}  // namespace

uint64_t peak_vnni_ymm(uint64_t blocks) {
  const __m256i a = _mm256_set1_epi8(static_cast<char>(g_seed));
  const __m256i b = _mm256_set1_epi8(static_cast<char>(g_seed + 1));
  __m256i c0 = a, c1 = a, c2 = a, c3 = a, c4 = a, c5 = a, c6 = b, c7 = b, c8 = b, c9 = b, c10 = b, c11 = b;
  for (uint64_t i = 0; i < blocks; ++i)
    __asm__ volatile(
        "%{vex%} vpdpbusd %[b], %[a], %[c0]\n\t%{vex%} vpdpbusd %[b], %[a], %[c1]\n\t"
        "%{vex%} vpdpbusd %[b], %[a], %[c2]\n\t%{vex%} vpdpbusd %[b], %[a], %[c3]\n\t"
        "%{vex%} vpdpbusd %[b], %[a], %[c4]\n\t%{vex%} vpdpbusd %[b], %[a], %[c5]\n\t"
        "%{vex%} vpdpbusd %[b], %[a], %[c6]\n\t%{vex%} vpdpbusd %[b], %[a], %[c7]\n\t"
        "%{vex%} vpdpbusd %[b], %[a], %[c8]\n\t%{vex%} vpdpbusd %[b], %[a], %[c9]\n\t"
        "%{vex%} vpdpbusd %[b], %[a], %[c10]\n\t%{vex%} vpdpbusd %[b], %[a], %[c11]\n\t"
        : [c0] "+x"(c0), [c1] "+x"(c1), [c2] "+x"(c2), [c3] "+x"(c3), [c4] "+x"(c4), [c5] "+x"(c5), [c6] "+x"(c6),
          [c7] "+x"(c7), [c8] "+x"(c8), [c9] "+x"(c9), [c10] "+x"(c10), [c11] "+x"(c11)
        : [a] "x"(a), [b] "x"(b));
  __m256i s = _mm256_add_epi32(_mm256_add_epi32(_mm256_add_epi32(c0, c1), _mm256_add_epi32(c2, c3)),
                               _mm256_add_epi32(_mm256_add_epi32(c4, c5), _mm256_add_epi32(c6, c7)));
  s = _mm256_add_epi32(s, _mm256_add_epi32(_mm256_add_epi32(c8, c9), _mm256_add_epi32(c10, c11)));
  alignas(32) int32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), s);
  g_sink = wrapping_lane_sum(lanes);
  return blocks * 12 * 32;
}

}  // namespace grconv::bench::detail
