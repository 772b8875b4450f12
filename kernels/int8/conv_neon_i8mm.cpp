// int8 kernels on ARMv8.6-A I8MM cores (Cortex-A510/A710/X2, Neoverse V1/N2, ...). Two instructions of the
// extension, both unsigned activation × signed weight, so nothing needs re-biasing:
//   * usmmla (2×8 · 8×2 matrix multiply, 32 MACs) for the plain and transposed convolutions with ≥ 8 input
//     channels (conv2, conv3, the residual blocks, conv4, conv5): conv_usmmla_neon.hpp;
//   * usdot (4 products per 32-bit lane, 16 MACs: the AVX-512 VNNI vpdpbusd semantics, 4 lanes wide) through
//     the shared engine for everything else: conv1 (4 input channels) and the heads.
// Compiled with -march=armv8.2-a+dotprod+i8mm (cmake/GrconvTargets.cmake). Which path a layer takes is a pure
// function of its geometry (usmmla_applies), so pack, sizes and run always agree.
#include <arm_neon.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/conv_usmmla_neon.hpp"
#include "kernels/int8/simd_neon_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonUsdot : NeonBase {
  static constexpr int kStepChannels = 4;
  static constexpr int kElemBytes = 1;
  // The 4-step loop holds 2 × 4 weights, the accumulators and the pixels' 16-byte loads (GCC hoists them all):
  // 2 × 8 pixels needed 33 registers and spilled an accumulator; 2 × 7 fits.
  static constexpr int kMaxP2 = 7;
  static V load_w(const uint8_t* p) { return vreinterpretq_s32_u8(vld1q_u8(p)); }
  static V bcast(const uint8_t* p) { return bcast_u32(p); }
  static V dot(V acc, V x, V w) { return vusdotq_s32(acc, vreinterpretq_u8_s32(x), vreinterpretq_s8_s32(w)); }
  // 4 groups of a pixel; sudot by element takes the signed weights as the vector, the u8 group by lane.
  static V load_quad(const uint8_t* p) { return vreinterpretq_s32_u8(vld1q_u8(p)); }
  static V rebias_quad(V x) { return x; }
  template <int L>
  static V dot_lane(V acc, V x, V w) {
    return vsudotq_laneq_s32(acc, vreinterpretq_s8_s32(w), vreinterpretq_u8_s32(x), L);
  }
  static void widen_row(int16_t*, const uint8_t*, int64_t) {}
};

using T = NeonUsdot;

// usmmla where usmmla_applies(g), the usdot engine elsewhere: pack, sizes and run pick by the same test.
size_t conv_packed_size(const ConvGeometry& g) {
  return usmmla_applies(g) ? usmmla_packed_size<T>(g, false) : simd_packed_size<T>(g, false);
}
void conv_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  if (usmmla_applies(g)) usmmla_pack<T>(g, p, false, packed);
  else simd_pack<T>(g, p, false, packed);
}
void conv_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
              const ActivationView& out, int row_begin, int row_end, void* scratch) {
  if (usmmla_applies(g)) usmmla_conv<T>(g, packed, in, stage, out, row_begin, row_end);
  else simd_conv<T>(g, packed, in, stage, out, row_begin, row_end, scratch);
}
size_t conv_transpose_packed_size(const ConvGeometry& g) {
  return usmmla_applies(g) ? usmmla_packed_size<T>(g, true) : simd_packed_size<T>(g, true);
}
void conv_transpose_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  if (usmmla_applies(g)) usmmla_pack<T>(g, p, true, packed);
  else simd_pack<T>(g, p, true, packed);
}
void conv_transpose_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
                        const ActivationView& out, int row_begin, int row_end, void* scratch) {
  if (usmmla_applies(g)) usmmla_conv_transpose<T>(g, packed, in, stage, out, row_begin, row_end);
  else simd_conv_transpose<T>(g, packed, in, stage, out, row_begin, row_end, scratch);
}

}  // namespace

// The scratch sizes are the engine's (0: usmmla reads u8 in place). The heads (4 outputs, float out) stay on
// usdot: half of every 8-channel usmmla block would be padding.
constinit const Int8Kernels neon_i8mm_kernels = {
    .isa = Isa::neon_i8mm,
    .conv = {"conv_u8s8_16x6_usmmla_4c_usdot__neon_i8mm", conv_packed_size, conv_pack, simd_conv_scratch_size<T>,
             conv_run},
    .conv_transpose = {"conv_transpose_u8s8_subpixel_16x6_usmmla_4c_usdot__neon_i8mm", conv_transpose_packed_size,
                       conv_transpose_pack, simd_conv_transpose_scratch_size<T>, conv_transpose_run},
    .heads = simd_heads_op<T>("heads_u8s8_f32_4c_usdot__neon_i8mm"),
    .quantize_input = simd_quantize_input<T>,
    .quantize_input_name = "quantize_input_4c__neon_i8mm",
    .fixed_point = simd_fixed_point_arrays<T>(),
};

}  // namespace grconv::kernels::int8
