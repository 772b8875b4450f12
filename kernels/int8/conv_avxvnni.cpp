// int8 kernels on AVX-VNNI (VEX vpdpbusd on ymm: Alder Lake, Zen 5): 8 output channels per accumulator,
// tiles of 2 channel blocks × 6 pixels or 1 block × 12 pixels within the 16 ymm registers. The engine is
// conv_simd_impl.hpp; the 256-bit primitives are simd_ymm_traits.hpp. The heads put pixels in the lanes
// instead (heads_pixel_lanes.hpp).
#include <immintrin.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/heads_pixel_lanes.hpp"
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

// Pixel-lane heads (heads_pixel_lanes.hpp; simd_ymm_traits.hpp): 8 pixels × 4 channels per ymm.
struct AvxVnniPixelLanes : YmmPixelLanes<false> {
  static V dot(V acc, V x, V w) { return _mm256_dpbusd_avx_epi32(acc, x, w); }
};

void heads_pixel_lanes(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
                       int row_begin, int row_end, void* scratch) {
  pixel_lane_heads_run<AvxVnniPixelLanes, AvxVnni>(g, packed, in, out, row_begin, row_end, scratch);
}

}  // namespace

namespace avxvnni {
size_t heads_packed_size(const ConvGeometry& g) { return pixel_lane_heads_packed_size<AvxVnniPixelLanes, AvxVnni>(g); }
void heads_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  pixel_lane_heads_pack<AvxVnniPixelLanes, AvxVnni>(g, p, packed);
}
size_t heads_scratch_size(const ConvGeometry& g) { return pixel_lane_heads_scratch_size<AvxVnniPixelLanes, AvxVnni>(g); }
}  // namespace avxvnni
}  // namespace grconv::kernels::int8

GRCONV_DEFINE_INT8_SIMD_KERNELS(avxvnni, AvxVnni, heads_pixel_lanes)
