#pragma once
// Entry points of the SIMD int8 kernels, one namespace per ISA (avx512vnni, avxvnni, avx2). Each set is
// defined in kernels/int8/conv_<isa>.cpp (compiled with that ISA's flags) and plugged into the dispatch
// table by kernels/int8/register_<isa>.cpp. Call them only when cpu_features() says the CPU has the ISA.
// Semantics: int8_ops.hpp (every function is bit-exact with its scalar reference); design:
// kernels/int8/conv_simd_impl.hpp and docs/kernels.md.
#include <cstddef>
#include <cstdint>

#include "kernels/int8/int8_ops.hpp"

#define GRCONV_DECLARE_INT8_SIMD_KERNELS(isa)                                                                  \
  namespace grconv::kernels::int8::isa {                                                                     \
  size_t conv_packed_size(const ConvGeometry& g);                                                            \
  void conv_pack(const ConvGeometry& g, const ConvParams& p, void* packed);                                  \
  size_t conv_scratch_size(const ConvGeometry& g);                                                           \
  void conv_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage, \
                const ActivationView& out, int row_begin, int row_end, void* scratch);                        \
  size_t conv_transpose_packed_size(const ConvGeometry& g);                                                  \
  void conv_transpose_pack(const ConvGeometry& g, const ConvParams& p, void* packed);                        \
  size_t conv_transpose_scratch_size(const ConvGeometry& g);                                                 \
  void conv_transpose_run(const ConvGeometry& g, const void* packed, const ActivationView& in,               \
                          const OutputStage& stage, const ActivationView& out, int row_begin, int row_end,   \
                          void* scratch);                                                                    \
  void heads_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out, \
                 int row_begin, int row_end, void* scratch);                                                 \
  void quantize_input(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,  \
                      int row_end);                                                                          \
  /* Vector fixed point, lane by lane (tests): out[i] = f(a[i], b[i]) as in fixed_point.hpp. */               \
  void srdhm_array(const int32_t* a, const int32_t* b, int32_t* out, size_t n);                              \
  void rounding_divide_by_pot_array(const int32_t* x, const int32_t* exponent, int32_t* out, size_t n);      \
  void multiply_by_quantized_multiplier_array(const int32_t* x, const int32_t* multiplier, const int32_t* shift, \
                                              int32_t* out, size_t n);                                       \
  }

GRCONV_DECLARE_INT8_SIMD_KERNELS(avx512vnni)
GRCONV_DECLARE_INT8_SIMD_KERNELS(avxvnni)
GRCONV_DECLARE_INT8_SIMD_KERNELS(avx2)

// Heads with their own packing (pixels in the lanes: heads_pixel_lanes.hpp); their heads_run takes only
// blobs made by heads_pack. The other ISAs' (neon*) heads_run takes conv_pack blobs.
#define GRCONV_DECLARE_INT8_PIXEL_LANE_HEADS(isa)                                   \
  namespace grconv::kernels::int8::isa {                                           \
  size_t heads_packed_size(const ConvGeometry& g);                                 \
  void heads_pack(const ConvGeometry& g, const ConvParams& p, void* packed);       \
  size_t heads_scratch_size(const ConvGeometry& g);                                \
  }
GRCONV_DECLARE_INT8_PIXEL_LANE_HEADS(avx512vnni)
GRCONV_DECLARE_INT8_PIXEL_LANE_HEADS(avxvnni)
GRCONV_DECLARE_INT8_PIXEL_LANE_HEADS(avx2)

// Defines the whole entry-point set of one ISA from its traits (used once, in conv_<isa>.cpp); `heads` is the
// heads kernel (simd_heads<Traits> or an ISA-specific one with the same signature).
#define GRCONV_DEFINE_INT8_SIMD_KERNELS(isa, Traits, heads)                                                           \
  namespace grconv::kernels::int8::isa {                                                                     \
  size_t conv_packed_size(const ConvGeometry& g) { return simd_packed_size<Traits>(g, false); }             \
  void conv_pack(const ConvGeometry& g, const ConvParams& p, void* packed) { simd_pack<Traits>(g, p, false, packed); } \
  size_t conv_scratch_size(const ConvGeometry& g) { return simd_scratch_size<Traits>(g, false); }           \
  void conv_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage, \
                const ActivationView& out, int row_begin, int row_end, void* scratch) {                      \
    simd_conv<Traits>(g, packed, in, stage, out, row_begin, row_end, scratch);                               \
  }                                                                                                          \
  size_t conv_transpose_packed_size(const ConvGeometry& g) { return simd_packed_size<Traits>(g, true); }    \
  void conv_transpose_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {                       \
    simd_pack<Traits>(g, p, true, packed);                                                                   \
  }                                                                                                          \
  size_t conv_transpose_scratch_size(const ConvGeometry& g) { return simd_scratch_size<Traits>(g, true); }  \
  void conv_transpose_run(const ConvGeometry& g, const void* packed, const ActivationView& in,               \
                          const OutputStage& stage, const ActivationView& out, int row_begin, int row_end,   \
                          void* scratch) {                                                                   \
    simd_conv_transpose<Traits>(g, packed, in, stage, out, row_begin, row_end, scratch);                     \
  }                                                                                                          \
  void heads_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out, \
                 int row_begin, int row_end, void* scratch) {                                                \
    heads(g, packed, in, out, row_begin, row_end, scratch);                                                  \
  }                                                                                                          \
  void quantize_input(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,  \
                      int row_end) {                                                                         \
    simd_quantize_input<Traits>(input, inv_scale, out, row_begin, row_end);                                  \
  }                                                                                                          \
  void srdhm_array(const int32_t* a, const int32_t* b, int32_t* out, size_t n) {                             \
    simd_srdhm_array<Traits>(a, b, out, n);                                                                  \
  }                                                                                                          \
  void rounding_divide_by_pot_array(const int32_t* x, const int32_t* exponent, int32_t* out, size_t n) {     \
    simd_rdbp_array<Traits>(x, exponent, out, n);                                                            \
  }                                                                                                          \
  void multiply_by_quantized_multiplier_array(const int32_t* x, const int32_t* multiplier, const int32_t* shift, \
                                              int32_t* out, size_t n) {                                      \
    simd_mbqm_array<Traits>(x, multiplier, shift, out, n);                                                   \
  }                                                                                                          \
  }
