// int8 kernels for every ARMv8-A core (no dot-product extension: Cortex-A53/A72 class). A u8 × s8 product
// does not fit the 8-bit multiply-accumulates (umlal/smlal on bytes wrap in 16 bits), so, as on AVX2, each
// input row is widened once to int16 in scratch, and the weights are packed as int16, channel by channel within
// a step (kChannelMajorSteps: [w(ch 2j, lanes 0..3) | w(ch 2j+1, lanes 0..3)]). smlal/smlal2 by element
// multiply the 4 output channels of one input channel by one int16 activation and add the exact int32
// products to the accumulator: 4 MACs per instruction and nothing else per step, no broadcast, no pairwise add
// (smull + smull2 + addp + add did 8 MACs in 4 instructions, two of them competing for the vector pipes).
// One 16-byte load gives a pixel's 8 channels, 4 steps (the engine's quad steps, has_quad_steps). 4 output
// channels per accumulator; tiles of 2 blocks × 8 pixels or 1 block × 12, the heads in tap pairs.
#include <arm_neon.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_neon_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonMull : NeonBase {
  static constexpr int kStepChannels = 2;  // two int16 input channels per 32-bit group
  static constexpr int kElemBytes = 2;
  static constexpr bool kChannelMajorSteps = true;
  static V load_w(const uint8_t* p) { return vreinterpretq_s32_s16(vld1q_s16(reinterpret_cast<const int16_t*>(p))); }
  static V bcast(const uint8_t* p) { return bcast_u32(p); }
  // w = [w(c0, lanes 0..3) | w(c1, lanes 0..3)], group 0 of x = [x(c0) x(c1)]:
  // acc[l] += x(c0)·w(c0, l) + x(c1)·w(c1, l).
  static V dot(V acc, V x, V w) { return dot_lane<1>(dot_lane<0>(acc, x, w), x, w); }
  // 8 int16 channels of a pixel = 4 groups (steps); the quad loops take one channel per dot_lane: channel L of
  // the quad times the half of step L / 2's weights that belongs to it.
  static constexpr int kQuadSplit = 2;
  static V load_quad(const uint8_t* p) { return load_w(p); }
  static V rebias_quad(V x) { return x; }
  template <int L>
  static V dot_lane(V acc, V x, V w) {
    const int16x8_t xs = vreinterpretq_s16_s32(x), ws = vreinterpretq_s16_s32(w);
    if constexpr (L % 2 == 0) return vmlal_laneq_s16(acc, vget_low_s16(ws), xs, L);
    else return vmlal_high_laneq_s16(acc, ws, xs, L);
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
