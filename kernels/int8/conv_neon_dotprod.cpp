// int8 kernels on ARMv8.2-A+dotprod cores (Cortex-A55/A76/A78, Neoverse N1, Apple M1, ...): sdot, 4 signed
// byte products per 32-bit lane. sdot has no unsigned × signed form, so each broadcast activation group is
// re-biased to int8 (x − 128, one eor with 0x80 per group, shared by every channel block of the tile) and the
// pack folds +128 · Σw into the bias by packing for the zero point z − 128:
//   Σ (x − 128) · w − (z − 128) · Σw = Σ (x − z) · w, exact in int32 as every sum here (int8_ops.hpp).
// Compiled with -march=armv8.2-a+dotprod (cmake/GrconvTargets.cmake).
#include <arm_neon.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_neon_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonSdot : NeonBase {
  static constexpr int kStepChannels = 4;
  static constexpr int kElemBytes = 1;
  // The 4-step loop holds 2 × 4 weights, the accumulators and the pixels' 16-byte loads (GCC hoists them all):
  // 2 × 8 pixels needed 33 registers and spilled an accumulator; 2 × 7 fits.
  static constexpr int kMaxP2 = 7;
  static V load_w(const uint8_t* p) { return vreinterpretq_s32_u8(vld1q_u8(p)); }
  static V bcast(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return vreinterpretq_s32_u32(vdupq_n_u32(v ^ 0x80808080u));  // u8 → u8 − 128 as int8
  }
  static V dot(V acc, V x, V w) { return vdotq_s32(acc, vreinterpretq_s8_s32(x), vreinterpretq_s8_s32(w)); }
  // 4 groups of a pixel; rebias_quad re-biases all 4 with one eor (for every channel block of the tile).
  static V load_quad(const uint8_t* p) { return vreinterpretq_s32_u8(vld1q_u8(p)); }
  static V rebias_quad(V x) { return vreinterpretq_s32_u8(veorq_u8(vreinterpretq_u8_s32(x), vdupq_n_u8(0x80))); }
  template <int L>
  static V dot_lane(V acc, V x, V w) {
    return vdotq_laneq_s32(acc, vreinterpretq_s8_s32(w), vreinterpretq_s8_s32(x), L);
  }
  static void widen_row(int16_t*, const uint8_t*, int64_t) {}
};

// The parameters as the re-biased activations see them.
ConvParams rebiased(const ConvParams& p) {
  ConvParams q = p;
  q.input_zero_point = p.input_zero_point - 128;
  return q;
}

// The engine's pack for the re-biased activations; sizes and run are the engine's own.
void conv_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  simd_pack<NeonSdot>(g, rebiased(p), false, packed);
}
void conv_transpose_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  simd_pack<NeonSdot>(g, rebiased(p), true, packed);
}

}  // namespace

constinit const Int8Kernels neon_dotprod_kernels = {
    .isa = Isa::neon_dotprod,
    .conv = {"conv_u8s8_4c_sdot__neon_dotprod", simd_conv_packed_size<NeonSdot>, conv_pack,
             simd_conv_scratch_size<NeonSdot>, simd_conv<NeonSdot>},
    .conv_transpose = {"conv_transpose_u8s8_4c_subpixel_sdot__neon_dotprod", simd_conv_transpose_packed_size<NeonSdot>,
                       conv_transpose_pack, simd_conv_transpose_scratch_size<NeonSdot>, simd_conv_transpose<NeonSdot>},
    .heads = {"heads_u8s8_f32_4c_sdot__neon_dotprod", simd_conv_packed_size<NeonSdot>, conv_pack,
              simd_conv_scratch_size<NeonSdot>, simd_heads<NeonSdot>},
    .quantize_input = simd_quantize_input<NeonSdot>,
    .quantize_input_name = "quantize_input_4c__neon_dotprod",
    .fixed_point = simd_fixed_point_arrays<NeonSdot>(),
};

}  // namespace grconv::kernels::int8
