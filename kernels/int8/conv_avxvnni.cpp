// int8 kernels on AVX-VNNI (VEX vpdpbusd on ymm: Alder Lake, Zen 5): 8 output channels per accumulator,
// tiles of 2 channel blocks × 6 pixels or 1 block × 12 pixels within the 16 ymm registers. The engine is
// conv_simd_impl.hpp; the 256-bit primitives are simd_ymm_traits.hpp. The heads put pixels in the lanes
// instead (heads_pixel_lanes.hpp).
#include <immintrin.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/heads_pixel_lanes.hpp"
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

// Pixel-lane heads (heads_pixel_lanes.hpp; simd_ymm_traits.hpp): 8 pixels × 4 channels per ymm.
struct AvxVnniPixelLanes : YmmPixelLanes<false> {
  static V dot(V acc, V x, V w) { return _mm256_dpbusd_avx_epi32(acc, x, w); }
};

}  // namespace

constinit const Int8Kernels avxvnni_kernels = {
    .isa = Isa::avxvnni,
    .conv = simd_conv_op<AvxVnni>("conv_u8s8_8c__avxvnni"),
    .conv_transpose = simd_conv_transpose_op<AvxVnni>("conv_transpose_u8s8_8c_subpixel__avxvnni"),
    .heads = pixel_lane_heads_op<AvxVnniPixelLanes, AvxVnni>("heads_u8s8_f32_8px__avxvnni"),
    .quantize_input = simd_quantize_input<AvxVnni>,
    .quantize_input_name = "quantize_input_4c__avxvnni",
    .fixed_point = simd_fixed_point_arrays<AvxVnni>(),
};

}  // namespace grconv::kernels::int8
