// int8 kernels on ARMv8.2-A+dotprod cores (Cortex-A55/A76/A78, Neoverse N1, Apple M1, ...): sdot, 4 signed
// byte products per 32-bit lane. sdot has no unsigned × signed form, so each broadcast activation group is
// re-biased to int8 (x − 128, one eor with 0x80 per group, shared by every channel block of the tile) and the
// pack folds +128 · Σw into the bias by packing for the zero point z − 128:
//   Σ (x − 128) · w − (z − 128) · Σw = Σ (x − z) · w, exact in int32 as every sum here (int8_ops.hpp).
// Compiled with -march=armv8.2-a+dotprod (cmake/GrconvTargets.cmake).
#include <arm_neon.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_kernels_neon.hpp"
#include "kernels/int8/simd_neon_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct NeonSdot : NeonBase {
  static constexpr int kStepChannels = 4;
  static constexpr int kElemBytes = 1;
  static V load_w(const uint8_t* p) { return vreinterpretq_s32_u8(vld1q_u8(p)); }
  static V bcast(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return vreinterpretq_s32_u32(vdupq_n_u32(v ^ 0x80808080u));  // u8 → u8 − 128 as int8
  }
  static V dot(V acc, V x, V w) { return vdotq_s32(acc, vreinterpretq_s8_s32(x), vreinterpretq_s8_s32(w)); }
  static void widen_row(int16_t*, const uint8_t*, int64_t) {}
};

// The parameters as the re-biased activations see them.
ConvParams rebiased(const ConvParams& p) {
  ConvParams q = p;
  q.input_zero_point = p.input_zero_point - 128;
  return q;
}

}  // namespace
}  // namespace grconv::kernels::int8

// The generic entry points (GRCONV_DEFINE_INT8_SIMD_KERNELS) with the re-biasing pack.
namespace grconv::kernels::int8::neon_dotprod {
using T = NeonSdot;
size_t conv_packed_size(const ConvGeometry& g) { return simd_packed_size<T>(g, false); }
void conv_pack(const ConvGeometry& g, const ConvParams& p, void* packed) { simd_pack<T>(g, rebiased(p), false, packed); }
size_t conv_scratch_size(const ConvGeometry& g) { return simd_scratch_size<T>(g, false); }
void conv_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
              const ActivationView& out, int row_begin, int row_end, void* scratch) {
  simd_conv<T>(g, packed, in, stage, out, row_begin, row_end, scratch);
}
size_t conv_transpose_packed_size(const ConvGeometry& g) { return simd_packed_size<T>(g, true); }
void conv_transpose_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  simd_pack<T>(g, rebiased(p), true, packed);
}
size_t conv_transpose_scratch_size(const ConvGeometry& g) { return simd_scratch_size<T>(g, true); }
void conv_transpose_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
                        const ActivationView& out, int row_begin, int row_end, void* scratch) {
  simd_conv_transpose<T>(g, packed, in, stage, out, row_begin, row_end, scratch);
}
void heads_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
               int row_begin, int row_end, void* scratch) {
  simd_heads<T>(g, packed, in, out, row_begin, row_end, scratch);
}
void quantize_input(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,
                    int row_end) {
  simd_quantize_input<T>(input, inv_scale, out, row_begin, row_end);
}
void srdhm_array(const int32_t* a, const int32_t* b, int32_t* out, size_t n) { simd_srdhm_array<T>(a, b, out, n); }
void rounding_divide_by_pot_array(const int32_t* x, const int32_t* exponent, int32_t* out, size_t n) {
  simd_rdbp_array<T>(x, exponent, out, n);
}
void multiply_by_quantized_multiplier_array(const int32_t* x, const int32_t* multiplier, const int32_t* shift,
                                            int32_t* out, size_t n) {
  simd_mbqm_array<T>(x, multiplier, shift, out, n);
}
}  // namespace grconv::kernels::int8::neon_dotprod
