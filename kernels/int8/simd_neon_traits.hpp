#pragma once
// 128-bit Advanced SIMD primitives shared by the aarch64 int8 kernels (4 output channels per accumulator, 32
// vector registers): everything of the conv_simd_impl.hpp traits interface except the dot product itself.
// Included only by conv_neon*.cpp; internal linkage, so each translation unit keeps its own copy compiled
// with its own -march. Every primitive equals its scalar form in fixed_point.hpp / int8_ops.hpp lane by lane.
#include <arm_neon.h>

#include <cstdint>
#include <cstring>

#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonBase {
  static constexpr int kLanes = 4;
  static constexpr int kRegisters = 32;
  // With 4 lanes only layers of ≤ 4 output channels have a single channel block, so the kernel-width tiles
  // would never run in GR-ConvNet; leaving them out halves the number of tile instantiations.
  static constexpr bool kKernelWidthBlocking = false;
  // GCC hoists every broadcast of a step before its dot products, so a tile needs P accumulators per block
  // + P broadcasts + the weights: 2 blocks × 12 pixels spilled accumulators to the stack (seen in the
  // disassembly); 2 × 8 and 1 × 12 fit the 32 registers.
  static constexpr int kMaxP1 = 12;
  static constexpr int kMaxP2 = 8;
  using V = int32x4_t;

  static V load(const int32_t* p) { return vld1q_s32(p); }
  static void store(int32_t* p, V v) { vst1q_s32(p, v); }
  static V set1(int32_t v) { return vdupq_n_s32(v); }
  static V add(V a, V b) { return vaddq_s32(a, b); }
  static V sub(V a, V b) { return vsubq_s32(a, b); }
  static V max(V a, V b) { return vmaxq_s32(a, b); }
  static V min(V a, V b) { return vminq_s32(a, b); }

  // sqrdmulh is (2·a·b + 2^31) >> 32 = floor((a·b + 2^30) / 2^31), saturating INT32_MIN² to INT32_MAX:
  // exactly saturating_rounding_doubling_high_mul (see the AVX-512 traits for the floor argument).
  static V srdhm_unsaturated(V a, V b) { return vqrdmulhq_s32(a, b); }
  static V srdhm(V a, V b) { return vqrdmulhq_s32(a, b); }
  // rounding_divide_by_pot, ties away from zero (vrshl would round ties up, so it is spelled out).
  static V rdbp(V x, V exponent, V mask, V threshold_base) {
    const V remainder = vandq_s32(x, mask);
    const V sign = vreinterpretq_s32_u32(vshrq_n_u32(vreinterpretq_u32_s32(x), 31));
    const V threshold = vaddq_s32(threshold_base, sign);
    const V q = vshlq_s32(x, vnegq_s32(exponent));  // a negative count is an arithmetic right shift
    return vsubq_s32(q, vreinterpretq_s32_u32(vcgtq_s32(remainder, threshold)));  // true is −1
  }
  static V shift_left(V x, int count) { return vshlq_s32(x, vdupq_n_s32(count)); }
  static V sat_left_shift(V x, V left) { return vqshlq_s32(x, left); }  // saturates to INT32_MIN / INT32_MAX

  // scvtf rounds to nearest even (the FPCR default), like float(acc); then one float32 multiply.
  static void cvt_f32_mul(V acc, const float* scale, float* out) {
    vst1q_f32(out, vmulq_f32(vcvtq_f32_s32(acc), vld1q_f32(scale)));
  }
  // Values are already clamped to [0, 255].
  static void store_u8(uint8_t* dst, V v, int n) {
    const uint16x4_t h = vmovn_u32(vreinterpretq_u32_s32(v));
    const uint8x8_t b = vmovn_u16(vcombine_u16(h, h));
    const uint32_t bytes = vget_lane_u32(vreinterpret_u32_u8(b), 0);
    std::memcpy(dst, &bytes, size_t(n));
  }
  static V load_u8(const uint8_t* src, int n) {
    uint32_t bytes = 0;
    std::memcpy(&bytes, src, size_t(n));
    const uint16x8_t w = vmovl_u8(vreinterpret_u8_u32(vdup_n_u32(bytes)));
    return vreinterpretq_s32_u32(vmovl_u16(vget_low_u16(w)));
  }
  // One 32-bit group (4 bytes) of the activation, in every lane.
  static V bcast_u32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return vreinterpretq_s32_u32(vdupq_n_u32(v));
  }

  static bool quantize_supports(int c) { return c >= 1 && c <= 4; }
  // 4 pixels of a channel_stride-4 tensor: channel ch's value goes to byte ch of each pixel's dword. fcvtns
  // rounds half to even whatever the FPCR mode, as nearbyint does in the default mode; a NaN gives 0, as the
  // scalar conversion does on aarch64.
  static void quantize_pixels(const float* src, int64_t plane, int c, const float* inv_scale, int32_t zero_point,
                              uint8_t* dst) {
    const float32x4_t lo = vdupq_n_f32(-kInputClamp), hi = vdupq_n_f32(kInputClamp);
    const V zp = vdupq_n_s32(zero_point), zero = vdupq_n_s32(0), top = vdupq_n_s32(255);
    uint32x4_t packed = vdupq_n_u32(0);
    for (int ch = 0; ch < c; ++ch) {
      float32x4_t t = vmulq_n_f32(vld1q_f32(src + ch * plane), inv_scale[ch]);
      t = vminq_f32(vmaxq_f32(t, lo), hi);
      V q = vaddq_s32(vcvtnq_s32_f32(t), zp);
      q = vminq_s32(vmaxq_s32(q, zero), top);
      packed = vorrq_u32(packed, vshlq_u32(vreinterpretq_u32_s32(q), vdupq_n_s32(8 * ch)));
    }
    alignas(16) uint8_t bytes[16];
    vst1q_u8(bytes, vreinterpretq_u8_u32(packed));
    if (c == 4) {
      std::memcpy(dst, bytes, 16);
    } else {
      for (int p = 0; p < 4; ++p) std::memcpy(dst + 4 * p, bytes + 4 * p, size_t(c));  // only channels [0, c)
    }
  }
};

}  // namespace
}  // namespace grconv::kernels::int8
