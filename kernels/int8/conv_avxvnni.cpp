// int8 kernels on AVX-VNNI (VEX vpdpbusd on ymm: Alder Lake, Zen 5): 8 output channels per accumulator,
// tiles of 2 channel blocks × 6 pixels or 1 block × 12 pixels within the 16 ymm registers. The engine is
// conv_simd_impl.hpp; the 256-bit primitives are simd_ymm_traits.hpp.
#include <immintrin.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_kernels.hpp"
#include "kernels/int8/simd_ymm_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct AvxVnni : Ymm {
  static constexpr int kStepChannels = 4;  // vpdpbusd: 4 u8 × s8 products per 32-bit lane
  static constexpr int kElemBytes = 1;
  static constexpr int kMaxP1 = 12;
  static constexpr int kMaxP2 = 6;
  static constexpr int kRegisters = 16;
  static constexpr bool kKernelWidthBlocking = false;  // 16 registers: 9 weights leave too few accumulators
  static V dot(V acc, V x, V w) { return _mm256_dpbusd_avx_epi32(acc, x, w); }
  static void widen_row(int16_t*, const uint8_t*, int64_t) {}
};

}  // namespace
}  // namespace grconv::kernels::int8

GRCONV_DEFINE_INT8_SIMD_KERNELS(avxvnni, AvxVnni, simd_heads<AvxVnni>)
