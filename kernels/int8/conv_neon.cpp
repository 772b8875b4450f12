// int8 kernels for every ARMv8-A core (no dot-product extension: Cortex-A53/A72 class). A u8 × s8 product
// does not fit the 8-bit multiply-accumulates (umlal/smlal on bytes wrap in 16 bits), so, as on AVX2, each
// input row is widened once to int16 in scratch and the weights are packed as int16 pairs: smull/smull2 give
// the exact int32 products of two input channels × 4 output channels and addp sums each pair, 8 MACs per
// 4 instructions. 4 output channels per accumulator; tiles of 2 blocks × 12 pixels or 1 block × 16 pixels.
#include <arm_neon.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_neon_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonMull : NeonBase {
  static constexpr int kStepChannels = 2;  // two int16 input channels per 32-bit group
  static constexpr int kElemBytes = 2;
  static V load_w(const uint8_t* p) { return vreinterpretq_s32_s16(vld1q_s16(reinterpret_cast<const int16_t*>(p))); }
  static V bcast(const uint8_t* p) { return bcast_u32(p); }
  // w = [lane0: w0 w1 | lane1: w0 w1 | ...], x = [x0 x1] in every lane: acc[l] += x0·w[l][0] + x1·w[l][1].
  static V dot(V acc, V x, V w) {
    const int16x8_t xs = vreinterpretq_s16_s32(x), ws = vreinterpretq_s16_s32(w);
    const int32x4_t lo = vmull_s16(vget_low_s16(xs), vget_low_s16(ws));  // lanes 0, 1 as product pairs
    const int32x4_t hi = vmull_high_s16(xs, ws);                         // lanes 2, 3
    return vaddq_s32(acc, vpaddq_s32(lo, hi));
  }
  // u8 → int16, `bytes` a multiple of 4 (whole channel groups).
  static void widen_row(int16_t* dst, const uint8_t* src, int64_t bytes) {
    int64_t i = 0;
    for (; i + 16 <= bytes; i += 16) {
      const uint8x16_t b = vld1q_u8(src + i);
      vst1q_s16(dst + i, vreinterpretq_s16_u16(vmovl_u8(vget_low_u8(b))));
      vst1q_s16(dst + i + 8, vreinterpretq_s16_u16(vmovl_high_u8(b)));
    }
    for (; i < bytes; ++i) dst[i] = int16_t(src[i]);
  }
};

}  // namespace

constinit const Int8Kernels neon_kernels = {
    .isa = Isa::neon,
    .conv = simd_conv_op<NeonMull>("conv_u8s8_4c__neon"),
    .conv_transpose = simd_conv_transpose_op<NeonMull>("conv_transpose_u8s8_4c_subpixel__neon"),
    .heads = simd_heads_op<NeonMull>("heads_u8s8_f32_4c__neon"),
    .quantize_input = simd_quantize_input<NeonMull>,
    .quantize_input_name = "quantize_input_4c__neon",
    .fixed_point = simd_fixed_point_arrays<NeonMull>(),
};

}  // namespace grconv::kernels::int8
