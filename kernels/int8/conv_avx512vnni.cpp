// int8 kernels on AVX-512 VNNI: vpdpbusd on zmm, 16 output channels per accumulator, tiles of up to
// 2 channel blocks × 12 pixels (24 of the 32 zmm registers) or 1 block × 16 pixels. The engine is
// conv_simd_impl.hpp; this file supplies the vector primitives.
//
// GCC 12's AVX-512 headers initialise their "undefined" vectors from themselves (GCC bug 105593), which
// -Wmaybe-uninitialized then reports inside the headers; the pragmas must precede the first include.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>

#include <climits>
#include <cstring>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/simd_kernels.hpp"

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
      t = _mm512_min_ps(_mm512_max_ps(t, lo), hi);  // a NaN becomes −clamp, as the scalar path's 0 output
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

}  // namespace
}  // namespace grconv::kernels::int8

GRCONV_DEFINE_INT8_SIMD_KERNELS(avx512vnni, Avx512Vnni)
