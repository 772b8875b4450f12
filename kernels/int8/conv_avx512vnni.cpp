// int8 kernels on AVX-512 VNNI: vpdpbusd on zmm, 16 output channels per accumulator, tiles of up to
// 2 channel blocks × 12 pixels (24 of the 32 zmm registers) or 1 block × 16 pixels. The engine is
// conv_simd_impl.hpp; this file supplies the vector primitives. The heads put pixels in the lanes instead
// (heads_pixel_lanes.hpp).
//
// GCC 12's AVX-512 headers initialise their "undefined" vectors from themselves (GCC bug 105593), which
// -Wmaybe-uninitialized then reports inside the headers; the pragmas must precede the first include.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <climits>
#include <cstring>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/heads_pixel_lanes.hpp"

namespace grconv::kernels::int8 {
namespace {

struct Avx512Vnni {
  static constexpr int kLanes = 16;
  static constexpr int kStepChannels = 4;  // vpdpbusd: 4 u8 × s8 products per 32-bit lane
  static constexpr int kElemBytes = 1;
  static constexpr int kMaxP1 = 16;
  static constexpr int kMaxP2 = 12;
  static constexpr int kRegisters = 32;
  static constexpr bool kKernelWidthBlocking = true;
  static constexpr bool kOutOfLineStage = true;  // conv_simd_output.hpp: store_block
  using V = __m512i;

  static V load_w(const uint8_t* p) { return _mm512_load_si512(p); }
  static V bcast(const uint8_t* p) {
    int32_t v;
    std::memcpy(&v, p, 4);
    return _mm512_set1_epi32(v);
  }
  static V dot(V acc, V x, V w) { return _mm512_dpbusd_epi32(acc, x, w); }

  static V load(const int32_t* p) { return _mm512_loadu_si512(p); }
  static void store(int32_t* p, V v) { _mm512_storeu_si512(p, v); }
  static V set1(int32_t v) { return _mm512_set1_epi32(v); }
  static V add(V a, V b) { return _mm512_add_epi32(a, b); }
  static V sub(V a, V b) { return _mm512_sub_epi32(a, b); }
  static V max(V a, V b) { return _mm512_max_epi32(a, b); }
  static V min(V a, V b) { return _mm512_min_epi32(a, b); }

  // saturating_rounding_doubling_high_mul: (a·b + 2^30) >> 31 on the 64-bit products (the ±nudge and
  // truncating division of the scalar form reduce to this floor), INT32_MIN² saturating to INT32_MAX;
  // without that case when b can never be INT32_MIN.
  static V srdhm_unsaturated(V a, V b) {
    const V nudge = _mm512_set1_epi64(int64_t(1) << 30);
    const V even = _mm512_add_epi64(_mm512_mul_epi32(a, b), nudge);
    const V odd = _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(a, 32), _mm512_srli_epi64(b, 32)), nudge);
    // even: bits 31..62 → low dword; odd: bits 31..62 → high dword.
    return _mm512_mask_blend_epi32(0xAAAA, _mm512_srli_epi64(even, 31), _mm512_slli_epi64(odd, 1));
  }
  static V srdhm(V a, V b) {
    const V int_min = _mm512_set1_epi32(INT_MIN);
    const __mmask16 both_min = _mm512_cmpeq_epi32_mask(a, int_min) & _mm512_cmpeq_epi32_mask(b, int_min);
    return _mm512_mask_mov_epi32(srdhm_unsaturated(a, b), both_min, _mm512_set1_epi32(INT_MAX));
  }
  // rounding_divide_by_pot with per-lane exponent, mask = 2^e − 1, threshold_base = mask >> 1.
  static V rdbp(V x, V exponent, V mask, V threshold_base) {
    const V remainder = _mm512_and_si512(x, mask);
    const V threshold = _mm512_add_epi32(threshold_base, _mm512_srli_epi32(x, 31));
    const V q = _mm512_srav_epi32(x, exponent);
    return _mm512_mask_add_epi32(q, _mm512_cmpgt_epi32_mask(remainder, threshold), q, _mm512_set1_epi32(1));
  }
  static V shift_left(V x, int count) { return _mm512_sll_epi32(x, _mm_cvtsi32_si128(count)); }

  // The fused ReLU output stage (conv_simd_output.hpp, store_block_relu) on 64-bit products: even channels in the
  // low dwords of the qwords, odd channels in the high dwords. The odd product is shifted by e − 1 only, which
  // leaves its result in the high dword (the low one is discarded by the blend): e ≥ 1 on every real channel.
  // Padded channels (multiplier 0, e = 0) compute values that are never stored.
  struct FusedRelu {
    V mult, mult_odd, add_even, add_odd, shift_even, shift_odd;
  };
  static FusedRelu fused_relu(const int32_t* multiplier, const int32_t* right, int32_t zero_point) {
    const V m = _mm512_loadu_si512(multiplier), e = _mm512_loadu_si512(right);
    const V e_even = _mm512_and_si512(e, _mm512_set1_epi64(0xFFFFFFFF)), e_odd = _mm512_srli_epi64(e, 32);
    // 2^30 + (1 + 2 · zero_point) · 2^(30 + e): the srdhm nudge, half of the divisor, the zero point.
    const V half_and_zero = _mm512_set1_epi64(1 + 2 * int64_t(zero_point)), nudge = _mm512_set1_epi64(int64_t(1) << 30);
    const V thirty = _mm512_set1_epi64(30);
    FusedRelu c;
    c.mult = m;
    c.mult_odd = _mm512_srli_epi64(m, 32);
    c.add_even = _mm512_add_epi64(nudge, _mm512_sllv_epi64(half_and_zero, _mm512_add_epi64(e_even, thirty)));
    c.add_odd = _mm512_add_epi64(nudge, _mm512_sllv_epi64(half_and_zero, _mm512_add_epi64(e_odd, thirty)));
    c.shift_even = _mm512_add_epi64(e_even, _mm512_set1_epi64(31));
    c.shift_odd = _mm512_sub_epi64(e_odd, _mm512_set1_epi64(1));
    return c;
  }
  static V requantize_relu(V acc, const FusedRelu& c) {
    const V even = _mm512_add_epi64(_mm512_mul_epi32(acc, c.mult), c.add_even);
    const V odd = _mm512_add_epi64(_mm512_mul_epi32(_mm512_srli_epi64(acc, 32), c.mult_odd), c.add_odd);
    return _mm512_mask_blend_epi32(0xAAAA, _mm512_srav_epi64(even, c.shift_even), _mm512_srav_epi64(odd, c.shift_odd));
  }
  static V sat_left_shift(V x, V left) {
    const V y = _mm512_sllv_epi32(x, left);
    const __mmask16 overflow = _mm512_cmpneq_epi32_mask(_mm512_srav_epi32(y, left), x);
    const V saturated = _mm512_xor_si512(_mm512_srai_epi32(x, 31), _mm512_set1_epi32(INT_MAX));
    return _mm512_mask_mov_epi32(y, overflow, saturated);
  }

  static void cvt_f32_mul(V acc, const float* scale, float* out) {
    _mm512_store_ps(out, _mm512_mul_ps(_mm512_cvtepi32_ps(acc), _mm512_loadu_ps(scale)));
  }
  static void store_u8(uint8_t* dst, V v, int n) {
    const __m128i bytes = _mm512_cvtepi32_epi8(v);  // values are already clamped to [0, 255]
    if (n == kLanes) _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), bytes);
    else _mm_mask_storeu_epi8(dst, __mmask16((1u << n) - 1), bytes);
  }
  static V load_u8(const uint8_t* src, int n) {
    const __m128i bytes = n == kLanes ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(src))
                                      : _mm_maskz_loadu_epi8(__mmask16((1u << n) - 1), src);
    return _mm512_cvtepu8_epi32(bytes);
  }

  static bool quantize_supports(int c) { return c >= 1 && c <= 4; }
  // 16 pixels of a channel_stride-4 tensor: each channel's 16 values land in byte `channel` of each dword.
  static void quantize_pixels(const float* src, int64_t plane, int c, const float* inv_scale, int32_t zero_point,
                              uint8_t* dst) {
    const __m512 lo = _mm512_set1_ps(-kInputClamp), hi = _mm512_set1_ps(kInputClamp);
    const V zp = _mm512_set1_epi32(zero_point), zero = _mm512_setzero_si512(), top = _mm512_set1_epi32(255);
    V packed = zero;
    for (int ch = 0; ch < c; ++ch) {
      __m512 t = _mm512_mul_ps(_mm512_loadu_ps(src + ch * plane), _mm512_set1_ps(inv_scale[ch]));
      t = _mm512_min_ps(_mm512_max_ps(t, lo), hi);        // a NaN becomes −clamp, as the scalar path's 0 output
      V q = _mm512_add_epi32(_mm512_cvtps_epi32(t), zp);  // round half to even (MXCSR default)
      q = _mm512_min_epi32(_mm512_max_epi32(q, zero), top);
      packed = _mm512_or_si512(packed, _mm512_sllv_epi32(q, _mm512_set1_epi32(8 * ch)));
    }
    if (c == 4) {
      _mm512_storeu_si512(dst, packed);
    } else {
      uint64_t mask = 0;
      for (int p = 0; p < 16; ++p) mask |= uint64_t((1u << c) - 1) << (4 * p);
      _mm512_mask_storeu_epi8(dst, __mmask64(mask), packed);
    }
  }
};

// Pixel-lane heads (heads_pixel_lanes.hpp): 16 pixels × 4 channels per zmm, up to 6 strips × 4 heads = 24
// accumulators.
struct Avx512PixelLanes {
  using V = __m512i;
  static constexpr int kPixels = 16;
  static constexpr int kMaxStrips = 6;
  static constexpr int kGroupChannels = 4;
  static V set1(int32_t v) { return _mm512_set1_epi32(v); }
  static V load(const uint8_t* p) { return _mm512_loadu_si512(p); }
  static V dot(V acc, V x, V w) { return _mm512_dpbusd_epi32(acc, x, w); }
  static void store_f32(float* dst, V acc, float scale, int n) {
    const __m512 v = _mm512_mul_ps(_mm512_cvtepi32_ps(acc), _mm512_set1_ps(scale));
    if (n == kPixels) _mm512_storeu_ps(dst, v);
    else _mm512_mask_storeu_ps(dst, __mmask16((1u << n) - 1), v);
  }
  // 16 pixels at a time, 4 groups at a time: vector v lane q = 16 bytes (groups 4m..4m+3) of pixel 4v + q;
  // vpermd makes lane j = group 4m + j of pixels 4v..4v+3; a 128-bit-lane transpose gathers group j of all 16.
  static void repack_row(const uint8_t* src, int n_src, int pixel_stride, uint8_t* dst, size_t plane_bytes, int groups,
                         int chunks) {
    const __m512i by_group = _mm512_setr_epi32(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15);
    const int quads = (groups + 3) / 4;
    for (int c = 0; c < chunks; ++c) {
      const int px0 = 16 * c;
      for (int m = 0; m < quads; ++m) {
        // Bytes of the quad inside the pixel (the last quad of a 20-byte pixel has 4): never read past it.
        const int quad_bytes = std::min(16, pixel_stride - 16 * m);
        const __mmask16 in_pixel = __mmask16((1u << quad_bytes) - 1);
        auto quad = [&](int px) {
          return px < n_src ? _mm_maskz_loadu_epi8(in_pixel, src + int64_t(px) * pixel_stride + 16 * m)
                            : _mm_setzero_si128();
        };
        __m512i w[4];
        for (int v = 0; v < 4; ++v) {
          const int px = px0 + 4 * v;
          __m512i x;
          if (pixel_stride == 16 && px + 4 <= n_src) {
            x = _mm512_loadu_si512(src + int64_t(px) * 16);
          } else {
            x = _mm512_castsi128_si512(quad(px));
            x = _mm512_inserti32x4(x, quad(px + 1), 1);
            x = _mm512_inserti32x4(x, quad(px + 2), 2);
            x = _mm512_inserti32x4(x, quad(px + 3), 3);
          }
          w[v] = _mm512_permutexvar_epi32(by_group, x);
        }
        const __m512i t0 = _mm512_shuffle_i32x4(w[0], w[1], _MM_SHUFFLE(1, 0, 1, 0));
        const __m512i t1 = _mm512_shuffle_i32x4(w[2], w[3], _MM_SHUFFLE(1, 0, 1, 0));
        const __m512i t2 = _mm512_shuffle_i32x4(w[0], w[1], _MM_SHUFFLE(3, 2, 3, 2));
        const __m512i t3 = _mm512_shuffle_i32x4(w[2], w[3], _MM_SHUFFLE(3, 2, 3, 2));
        const __m512i group[4] = {_mm512_shuffle_i32x4(t0, t1, _MM_SHUFFLE(2, 0, 2, 0)),
                                  _mm512_shuffle_i32x4(t0, t1, _MM_SHUFFLE(3, 1, 3, 1)),
                                  _mm512_shuffle_i32x4(t2, t3, _MM_SHUFFLE(2, 0, 2, 0)),
                                  _mm512_shuffle_i32x4(t2, t3, _MM_SHUFFLE(3, 1, 3, 1))};
        for (int j = 0; j < 4 && 4 * m + j < groups; ++j)
          _mm512_store_si512(dst + size_t(4 * m + j) * plane_bytes + size_t(px0) * 4, group[j]);
      }
    }
  }
};

}  // namespace

constinit const Int8Kernels avx512vnni_kernels = {
    .isa = Isa::avx512vnni,
    .conv = simd_conv_op<Avx512Vnni>("conv_u8s8_16c__avx512vnni"),
    .conv_transpose = simd_conv_transpose_op<Avx512Vnni>("conv_transpose_u8s8_16c_subpixel__avx512vnni"),
    .heads = pixel_lane_heads_op<Avx512PixelLanes, Avx512Vnni>("heads_u8s8_f32_16px__avx512vnni"),
    .quantize_input = simd_quantize_input<Avx512Vnni>,
    .quantize_input_name = "quantize_input_4c__avx512vnni",
    .fixed_point = simd_fixed_point_arrays<Avx512Vnni>(),
};

}  // namespace grconv::kernels::int8
