#pragma once
// 256-bit vector primitives shared by the AVX-VNNI and AVX2 int8 kernels (8 output channels per accumulator,
// 16 ymm registers). Included only by conv_avxvnni.cpp and conv_avx2.cpp; internal linkage, so each
// translation unit keeps its own copy compiled with its own flags.
#include <immintrin.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstring>

#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

struct Ymm {
  static constexpr int kLanes = 8;
  using V = __m256i;

  static V load_w(const uint8_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); }
  static V bcast(const uint8_t* p) {
    int32_t v;
    std::memcpy(&v, p, 4);
    return _mm256_set1_epi32(v);
  }
  static V load(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static void store(int32_t* p, V v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }
  static V set1(int32_t v) { return _mm256_set1_epi32(v); }
  static V add(V a, V b) { return _mm256_add_epi32(a, b); }
  static V sub(V a, V b) { return _mm256_sub_epi32(a, b); }
  static V max(V a, V b) { return _mm256_max_epi32(a, b); }
  static V min(V a, V b) { return _mm256_min_epi32(a, b); }

  // (a·b + 2^30) >> 31 on the 64-bit products (see the AVX-512 version); a logical 64-bit shift is enough
  // because only the low 32 bits of the shifted value are kept and the result fits in int32.
  static V srdhm_unsaturated(V a, V b) {
    const V nudge = _mm256_set1_epi64x(int64_t(1) << 30);
    const V even = _mm256_add_epi64(_mm256_mul_epi32(a, b), nudge);
    const V odd = _mm256_add_epi64(_mm256_mul_epi32(_mm256_srli_epi64(a, 32), _mm256_srli_epi64(b, 32)), nudge);
    return _mm256_blend_epi32(_mm256_srli_epi64(even, 31), _mm256_slli_epi64(odd, 1), 0xAA);
  }
  static V srdhm(V a, V b) {
    const V int_min = _mm256_set1_epi32(INT_MIN);
    const V both_min = _mm256_and_si256(_mm256_cmpeq_epi32(a, int_min), _mm256_cmpeq_epi32(b, int_min));
    return _mm256_blendv_epi8(srdhm_unsaturated(a, b), _mm256_set1_epi32(INT_MAX), both_min);
  }
  static V rdbp(V x, V exponent, V mask, V threshold_base) {
    const V remainder = _mm256_and_si256(x, mask);
    const V threshold = _mm256_add_epi32(threshold_base, _mm256_srli_epi32(x, 31));
    const V q = _mm256_srav_epi32(x, exponent);
    return _mm256_sub_epi32(q, _mm256_cmpgt_epi32(remainder, threshold));  // true is −1
  }
  static V shift_left(V x, int count) { return _mm256_sll_epi32(x, _mm_cvtsi32_si128(count)); }
  static V sat_left_shift(V x, V left) {
    const V y = _mm256_sllv_epi32(x, left);
    const V fits = _mm256_cmpeq_epi32(_mm256_srav_epi32(y, left), x);
    const V saturated = _mm256_xor_si256(_mm256_srai_epi32(x, 31), _mm256_set1_epi32(INT_MAX));
    return _mm256_blendv_epi8(saturated, y, fits);
  }

  static void cvt_f32_mul(V acc, const float* scale, float* out) {
    _mm256_store_ps(out, _mm256_mul_ps(_mm256_cvtepi32_ps(acc), _mm256_loadu_ps(scale)));
  }
  // Values are already clamped to [0, 255].
  static void store_u8(uint8_t* dst, V v, int n) {
    const V w16 = _mm256_packs_epi32(v, v);      // per 128-bit half: v0..v3 v0..v3 | v4..v7 v4..v7
    const V b8 = _mm256_packus_epi16(w16, w16);  // low dword of each half: v0..v3 | v4..v7
    const __m128i bytes = _mm_unpacklo_epi32(_mm256_castsi256_si128(b8), _mm256_extracti128_si256(b8, 1));
    if (n == kLanes) {
      _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), bytes);
    } else {
      alignas(16) uint8_t tmp[16];
      _mm_store_si128(reinterpret_cast<__m128i*>(tmp), bytes);
      std::memcpy(dst, tmp, size_t(n));
    }
  }
  static V load_u8(const uint8_t* src, int n) {
    uint64_t bytes = 0;
    std::memcpy(&bytes, src, size_t(n));
    return _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(int64_t(bytes)));
  }

  static bool quantize_supports(int c) { return c == 4; }
  // 8 pixels × 4 channels: channel ch's value goes to byte ch of each dword.
  static void quantize_pixels(const float* src, int64_t plane, int c, const float* inv_scale, int32_t zero_point,
                              uint8_t* dst) {
    const __m256 lo = _mm256_set1_ps(-kInputClamp), hi = _mm256_set1_ps(kInputClamp);
    const V zp = _mm256_set1_epi32(zero_point), zero = _mm256_setzero_si256(), top = _mm256_set1_epi32(255);
    V packed = zero;
    for (int ch = 0; ch < c; ++ch) {
      __m256 t = _mm256_mul_ps(_mm256_loadu_ps(src + ch * plane), _mm256_set1_ps(inv_scale[ch]));
      t = _mm256_min_ps(_mm256_max_ps(t, lo), hi);
      V q = _mm256_add_epi32(_mm256_cvtps_epi32(t), zp);
      q = _mm256_min_epi32(_mm256_max_epi32(q, zero), top);
      packed = _mm256_or_si256(packed, _mm256_sllv_epi32(q, _mm256_set1_epi32(8 * ch)));
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), packed);
  }
};

// Pixel-lane heads on ymm (heads_pixel_lanes.hpp): 8 pixels per vector, 2 strips × 4 heads = 8 accumulators
// + 4 broadcast weights + the operand within the 16 registers (the VEX vpdpbusd takes only its signed operand,
// the weights, from memory, and has no embedded broadcast). kWiden (AVX2): groups of 2 channels widened to
// int16 for vpmaddwd; else groups of 4 u8 channels for vpdpbusd. AVX2 loads only. The ISA adds dot().
template <bool kWiden>
struct YmmPixelLanes {
  using V = __m256i;
  static constexpr int kPixels = 8;
  static constexpr int kMaxStrips = 2;
  static constexpr int kGroupChannels = kWiden ? 2 : 4;
  static V set1(int32_t v) { return _mm256_set1_epi32(v); }
  static V load(const uint8_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static void store_f32(float* dst, V acc, float scale, int n) {
    const __m256 v = _mm256_mul_ps(_mm256_cvtepi32_ps(acc), _mm256_set1_ps(scale));
    if (n == kPixels) _mm256_storeu_ps(dst, v);
    else
      _mm256_maskstore_ps(dst, _mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)), v);
  }
  // 8 pixels at a time, 4 groups at a time ("quad" m: 16 bytes, or 8 bytes widened to 16): y_q = [pixel q |
  // pixel q + 4], then a 4 × 4 dword transpose within both 128-bit lanes gives group 4m + j of the 8 pixels.
  static void repack_row(const uint8_t* src, int n_src, int pixel_stride, uint8_t* dst, size_t plane_bytes, int groups,
                         int chunks) {
    constexpr int kQuadBytes = kWiden ? 8 : 16;  // source bytes per 4 groups
    const int quads = (groups + 3) / 4;
    for (int c = 0; c < chunks; ++c) {
      const int px0 = 8 * c;
      for (int m = 0; m < quads; ++m) {
        // Source bytes of the quad inside the pixel (a multiple of 4): never read past the pixel.
        const int have = std::min(kQuadBytes, pixel_stride - kQuadBytes * m);
        auto quad = [&](int px) {
          const uint8_t* p = src + int64_t(px) * pixel_stride + kQuadBytes * m;
          if (px >= n_src) return _mm_setzero_si128();
          if constexpr (kWiden) {
            int64_t v = 0;
            std::memcpy(&v, p, size_t(have));
            return _mm_cvtepu8_epi16(_mm_cvtsi64_si128(v));
          } else {
            if (have == 16) return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
            const __m128i in_pixel = _mm_cmpgt_epi32(_mm_set1_epi32(have / 4), _mm_setr_epi32(0, 1, 2, 3));
            return _mm_maskload_epi32(reinterpret_cast<const int*>(p), in_pixel);
          }
        };
        __m256i y[4];
        for (int q = 0; q < 4; ++q) y[q] = _mm256_set_m128i(quad(px0 + q + 4), quad(px0 + q));
        const __m256i t0 = _mm256_unpacklo_epi32(y[0], y[1]), t1 = _mm256_unpackhi_epi32(y[0], y[1]);
        const __m256i t2 = _mm256_unpacklo_epi32(y[2], y[3]), t3 = _mm256_unpackhi_epi32(y[2], y[3]);
        const __m256i group[4] = {_mm256_unpacklo_epi64(t0, t2), _mm256_unpackhi_epi64(t0, t2),
                                  _mm256_unpacklo_epi64(t1, t3), _mm256_unpackhi_epi64(t1, t3)};
        for (int j = 0; j < 4 && 4 * m + j < groups; ++j)
          _mm256_store_si256(reinterpret_cast<__m256i*>(dst + size_t(4 * m + j) * plane_bytes + size_t(px0) * 4),
                             group[j]);
      }
    }
  }
};

}  // namespace
}  // namespace grconv::kernels::int8
