// AVX2 peak loops in inline assembly: the int8 dot product without VNNI (vpmaddubsw → int16 pairs,
// vpmaddwd by ones → int32, vpaddd), 4 chains with their own weights; and fp32 FMA on ymm, 12 chains.
#include <immintrin.h>

#include "bench/peak/peak_loops.hpp"

namespace grconv::bench::detail {
namespace {
volatile int g_sink_i = 0;
volatile float g_sink_f = 0;
volatile int g_seed = 1;

int hsum(__m256i v) {
  alignas(32) int32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
  return wrapping_lane_sum(lanes);
}
}  // namespace

uint64_t peak_maddubs_ymm(uint64_t blocks) {
  const __m256i a = _mm256_set1_epi8(static_cast<char>(g_seed));
  const __m256i ones = _mm256_set1_epi16(1);
  const __m256i b0 = _mm256_set1_epi8(static_cast<char>(g_seed + 1)),
                b1 = _mm256_set1_epi8(static_cast<char>(g_seed + 2));
  const __m256i b2 = _mm256_set1_epi8(static_cast<char>(g_seed + 3)),
                b3 = _mm256_set1_epi8(static_cast<char>(g_seed + 4));
  __m256i c0 = a, c1 = a, c2 = a, c3 = a, t0, t1, t2, t3;
  for (uint64_t i = 0; i < blocks; ++i)
    __asm__ volatile(
        "vpmaddubsw %[b0], %[a], %[t0]\n\tvpmaddubsw %[b1], %[a], %[t1]\n\t"
        "vpmaddubsw %[b2], %[a], %[t2]\n\tvpmaddubsw %[b3], %[a], %[t3]\n\t"
        "vpmaddwd %[one], %[t0], %[t0]\n\tvpmaddwd %[one], %[t1], %[t1]\n\t"
        "vpmaddwd %[one], %[t2], %[t2]\n\tvpmaddwd %[one], %[t3], %[t3]\n\t"
        "vpaddd %[t0], %[c0], %[c0]\n\tvpaddd %[t1], %[c1], %[c1]\n\t"
        "vpaddd %[t2], %[c2], %[c2]\n\tvpaddd %[t3], %[c3], %[c3]\n\t"
        : [c0] "+x"(c0), [c1] "+x"(c1), [c2] "+x"(c2), [c3] "+x"(c3), [t0] "=&x"(t0), [t1] "=&x"(t1), [t2] "=&x"(t2),
          [t3] "=&x"(t3)
        : [a] "x"(a), [one] "x"(ones), [b0] "x"(b0), [b1] "x"(b1), [b2] "x"(b2), [b3] "x"(b3));
  g_sink_i = hsum(_mm256_add_epi32(_mm256_add_epi32(c0, c1), _mm256_add_epi32(c2, c3)));
  return blocks * 4 * 32;
}

uint64_t peak_fma_ymm(uint64_t blocks) {
  const __m256 a = _mm256_set1_ps(static_cast<float>(g_seed) * 0.999f);
  const __m256 b = _mm256_set1_ps(1e-7f);
  __m256 c0 = a, c1 = a, c2 = a, c3 = a, c4 = a, c5 = a, c6 = b, c7 = b, c8 = b, c9 = b, c10 = b, c11 = b;
  for (uint64_t i = 0; i < blocks; ++i)
    __asm__ volatile(
        "vfmadd231ps %[b], %[a], %[c0]\n\tvfmadd231ps %[b], %[a], %[c1]\n\t"
        "vfmadd231ps %[b], %[a], %[c2]\n\tvfmadd231ps %[b], %[a], %[c3]\n\t"
        "vfmadd231ps %[b], %[a], %[c4]\n\tvfmadd231ps %[b], %[a], %[c5]\n\t"
        "vfmadd231ps %[b], %[a], %[c6]\n\tvfmadd231ps %[b], %[a], %[c7]\n\t"
        "vfmadd231ps %[b], %[a], %[c8]\n\tvfmadd231ps %[b], %[a], %[c9]\n\t"
        "vfmadd231ps %[b], %[a], %[c10]\n\tvfmadd231ps %[b], %[a], %[c11]\n\t"
        : [c0] "+x"(c0), [c1] "+x"(c1), [c2] "+x"(c2), [c3] "+x"(c3), [c4] "+x"(c4), [c5] "+x"(c5), [c6] "+x"(c6),
          [c7] "+x"(c7), [c8] "+x"(c8), [c9] "+x"(c9), [c10] "+x"(c10), [c11] "+x"(c11)
        : [a] "x"(a), [b] "x"(b));
  __m256 s = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(c0, c1), _mm256_add_ps(c2, c3)),
                           _mm256_add_ps(_mm256_add_ps(c4, c5), _mm256_add_ps(c6, c7)));
  s = _mm256_add_ps(s, _mm256_add_ps(_mm256_add_ps(c8, c9), _mm256_add_ps(c10, c11)));
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, s);
  float total = 0;
  for (float v : lanes) total += v;
  g_sink_f = total;
  return blocks * 12 * 8 * 2;
}

}  // namespace grconv::bench::detail
