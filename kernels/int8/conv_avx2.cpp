// int8 kernels on AVX2 without VNNI. vpmaddubsw would add two u8 × s8 products into a SATURATING int16
// (255·127·2 > 32767), which would break bit-exactness for some inputs. Instead each input row is widened
// once to int16 in scratch (vpmovzxbw) and the weights are packed as int16 pairs, so vpmaddwd computes
// x0·w0 + x1·w1 exactly into int32 (|x·w| ≤ 255·127, no saturation possible for any data). Both routes use
// the same multiplier ports per 32 MACs, so nothing is lost against the saturating one. 8 output channels
// per accumulator; tiles of 2 channel blocks × 6 pixels or 1 block × 12 pixels in 16 ymm registers. The heads
// put pixels in the lanes instead (heads_pixel_lanes.hpp), with the same exact int16 route.
#include <immintrin.h>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/heads_pixel_lanes.hpp"
#include "kernels/int8/simd_ymm_traits.hpp"

namespace grconv::kernels::int8 {
namespace {

struct Avx2Madd : Ymm {
  static constexpr int kStepChannels = 2;  // vpmaddwd: 2 int16 products per 32-bit lane
  static constexpr int kElemBytes = 2;
  static constexpr int kMaxP1 = 12;
  static constexpr int kMaxP2 = 6;
  static constexpr int kRegisters = 16;
  static constexpr bool kKernelWidthBlocking = false;  // 16 registers: 9 weights leave too few accumulators
  static V dot(V acc, V x, V w) { return _mm256_add_epi32(acc, _mm256_madd_epi16(x, w)); }
  // u8 → int16, `bytes` a multiple of 4 (whole channel groups).
  static void widen_row(int16_t* dst, const uint8_t* src, int64_t bytes) {
    int64_t i = 0;
    for (; i + 16 <= bytes; i += 16)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + i),
                          _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i))));
    for (; i < bytes; ++i) dst[i] = int16_t(src[i]);
  }
};

// Pixel-lane heads (heads_pixel_lanes.hpp; simd_ymm_traits.hpp): 8 pixels × 2 channels (int16) per ymm.
struct Avx2PixelLanes : YmmPixelLanes<true> {
  static V dot(V acc, V x, V w) { return _mm256_add_epi32(acc, _mm256_madd_epi16(x, w)); }
};

}  // namespace

constinit const Int8Kernels avx2_kernels = {
    .isa = Isa::avx2,
    .conv = simd_conv_op<Avx2Madd>("conv_u8s8_8c__avx2"),
    .conv_transpose = simd_conv_transpose_op<Avx2Madd>("conv_transpose_u8s8_8c_subpixel__avx2"),
    .heads = pixel_lane_heads_op<Avx2PixelLanes, Avx2Madd>("heads_u8s8_f32_8px__avx2"),
    .quantize_input = simd_quantize_input<Avx2Madd>,
    .quantize_input_name = "quantize_input_4c__avx2",
    .fixed_point = simd_fixed_point_arrays<Avx2Madd>(),
};

}  // namespace grconv::kernels::int8
