#pragma once
// 256-bit vector primitives shared by the AVX-VNNI and AVX2 int8 kernels (8 output channels per accumulator,
// 16 ymm registers). Included only by conv_avxvnni.cpp and conv_avx2.cpp; internal linkage, so each
// translation unit keeps its own copy compiled with its own flags.
#include <immintrin.h>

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
    const V w16 = _mm256_packs_epi32(v, v);     // per 128-bit half: v0..v3 v0..v3 | v4..v7 v4..v7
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

}  // namespace
}  // namespace grconv::kernels::int8
