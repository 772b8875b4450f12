// Peak loops on zmm: 16 independent vpdpbusd / vfmadd231ps chains (latency 4–5 cycles × 2 issued per cycle
// needs ≥ 10 chains in flight). The loop bodies are inline assembly so the compiler can neither hoist nor
// spill anything: what is timed is exactly 16 instructions per block.
#include <immintrin.h>

#include "bench/peak/peak_loops.hpp"

namespace grconv::bench::detail {
namespace {
volatile int g_sink_i = 0;
volatile float g_sink_f = 0;
volatile int g_seed = 1;

// Horizontal sums through memory (GCC 12's _mm512_reduce_* trip -Wuninitialized inside its own headers).
int hsum(__m512i v) {
  alignas(64) int32_t lanes[16];
  _mm512_store_si512(lanes, v);
  return wrapping_lane_sum(lanes);
}
float hsum(__m512 v) {
  alignas(64) float lanes[16];
  _mm512_store_ps(lanes, v);
  float s = 0;
  for (float x : lanes) s += x;
  return s;
}
}  // namespace

// Two asm statements of 8 chains each per block (an asm takes at most 30 operands; "+v" counts twice).
#define GRCONV_PEAK_8(op, c0, c1, c2, c3, c4, c5, c6, c7)                                                      \
  __asm__ volatile(op " %[b], %[a], %[x0]\n\t" op " %[b], %[a], %[x1]\n\t" op " %[b], %[a], %[x2]\n\t" op      \
                      " %[b], %[a], %[x3]\n\t" op " %[b], %[a], %[x4]\n\t" op " %[b], %[a], %[x5]\n\t" op      \
                      " %[b], %[a], %[x6]\n\t" op " %[b], %[a], %[x7]\n\t"                                     \
                   : [x0] "+v"(c0), [x1] "+v"(c1), [x2] "+v"(c2), [x3] "+v"(c3), [x4] "+v"(c4), [x5] "+v"(c5), \
                     [x6] "+v"(c6), [x7] "+v"(c7)                                                              \
                   : [a] "v"(a), [b] "v"(b))

uint64_t peak_vnni_zmm(uint64_t blocks) {
  const __m512i a = _mm512_set1_epi8(static_cast<char>(g_seed));  // volatile seed: nothing can be folded
  const __m512i b = _mm512_set1_epi8(static_cast<char>(g_seed + 1));
  __m512i c0 = a, c1 = a, c2 = a, c3 = a, c4 = a, c5 = a, c6 = a, c7 = a;
  __m512i c8 = b, c9 = b, c10 = b, c11 = b, c12 = b, c13 = b, c14 = b, c15 = b;
  for (uint64_t i = 0; i < blocks; ++i) {
    GRCONV_PEAK_8("vpdpbusd", c0, c1, c2, c3, c4, c5, c6, c7);
    GRCONV_PEAK_8("vpdpbusd", c8, c9, c10, c11, c12, c13, c14, c15);
  }
  const __m512i s0 = _mm512_add_epi32(_mm512_add_epi32(_mm512_add_epi32(c0, c1), _mm512_add_epi32(c2, c3)),
                                      _mm512_add_epi32(_mm512_add_epi32(c4, c5), _mm512_add_epi32(c6, c7)));
  const __m512i s1 = _mm512_add_epi32(_mm512_add_epi32(_mm512_add_epi32(c8, c9), _mm512_add_epi32(c10, c11)),
                                      _mm512_add_epi32(_mm512_add_epi32(c12, c13), _mm512_add_epi32(c14, c15)));
  g_sink_i = hsum(_mm512_add_epi32(s0, s1));
  return blocks * 16 * 64;
}

uint64_t peak_fma_zmm(uint64_t blocks) {
  const __m512 a = _mm512_set1_ps(static_cast<float>(g_seed) * 0.999f);
  const __m512 b = _mm512_set1_ps(1e-7f);
  __m512 c0 = a, c1 = a, c2 = a, c3 = a, c4 = a, c5 = a, c6 = a, c7 = a;
  __m512 c8 = b, c9 = b, c10 = b, c11 = b, c12 = b, c13 = b, c14 = b, c15 = b;
  for (uint64_t i = 0; i < blocks; ++i) {
    GRCONV_PEAK_8("vfmadd231ps", c0, c1, c2, c3, c4, c5, c6, c7);
    GRCONV_PEAK_8("vfmadd231ps", c8, c9, c10, c11, c12, c13, c14, c15);
  }
  const __m512 s0 = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(c0, c1), _mm512_add_ps(c2, c3)),
                                  _mm512_add_ps(_mm512_add_ps(c4, c5), _mm512_add_ps(c6, c7)));
  const __m512 s1 = _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(c8, c9), _mm512_add_ps(c10, c11)),
                                  _mm512_add_ps(_mm512_add_ps(c12, c13), _mm512_add_ps(c14, c15)));
  g_sink_f = hsum(_mm512_add_ps(s0, s1));
  return blocks * 16 * 16 * 2;
}

}  // namespace grconv::bench::detail
