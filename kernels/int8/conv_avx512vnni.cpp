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
  static V shift_left(V x, int count) { return _mm512_sll_epi32(x, _mm_cvtsi32_si128(count)); }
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


// The heads (≤ 4 outputs, channel_stride 16 or 32: C = 16, 32) with every lane busy: lane (q, o) of an
// accumulator is head o of pixel q of a group of 4 consecutive pixels. The 4 pixels' bytes are contiguous;
// 128-bit lane q gets 16 bytes of pixel q (CS 32: one qword permute per half), vpshufd broadcasts each
// 4-channel group within the lanes, and the generic packed weights serve as they are: their first 128 bits
// (channels 0..3 of step j) broadcast to all four lanes. 4× fewer dot products than 16-channel blocks with
// 4 useful lanes; the float maps are written 16 pixels at a time after an in-register transpose.
constexpr int kHeadGroups = 8;  // groups of 4 pixels per tile: 8 accumulators, 8 weights, operands

// 128-bit lane q ← bytes [16·half, 16·half + 16) of pixel q, for 4 pixels of `CS` bytes starting at p (CS 16:
// one load; CS 32: two loads and one qword permute). `have` bytes from p may be read (a partial last group).
template <int CS>
inline __m512i pixel_quarters(const uint8_t* p, int half, int64_t have, const __m512i& pick_half0,
                              const __m512i& pick_half1) {
  if constexpr (CS == 16) {
    (void)half, (void)pick_half0, (void)pick_half1;
    return have >= 64 ? _mm512_loadu_si512(p) : _mm512_maskz_loadu_epi8((__mmask64(1) << std::max<int64_t>(have, 0)) - 1, p);
  } else {
    __m512i a, b;
    if (have >= 128) {
      a = _mm512_loadu_si512(p), b = _mm512_loadu_si512(p + 64);
    } else {
      const int64_t n0 = std::clamp<int64_t>(have, 0, 64), n1 = std::clamp<int64_t>(have - 64, 0, 64);
      a = _mm512_maskz_loadu_epi8(n0 >= 64 ? ~__mmask64(0) : (__mmask64(1) << n0) - 1, p);
      b = _mm512_maskz_loadu_epi8(n1 >= 64 ? ~__mmask64(0) : (__mmask64(1) << n1) - 1, p + 64);
    }
    return _mm512_permutex2var_epi64(a, half ? pick_half1 : pick_half0, b);
  }
}

template <int CS, int G>
void heads_tile(const ConvGeometry& g, const PackedView<Avx512Vnni>& pk, const PackLayout<Avx512Vnni>& l,
                const ActivationView& in, int oy, int x0, int valid, const FloatPlanes& out) {
  constexpr int kGroups = CS / 4, kHalves = CS / 16;
  const int k = g.kernel;
  // CS 32: qwords (2·half, 2·half + 1) of pixel q = a:b qword 4q + 2·half (+1).
  const __m512i pick_half0 = _mm512_setr_epi64(0, 1, 4, 5, 8, 9, 12, 13);
  const __m512i pick_half1 = _mm512_setr_epi64(2, 3, 6, 7, 10, 11, 14, 15);
  const __m512i bias = _mm512_broadcast_i32x4(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pk.bias)));
  __m512i acc[G];
#pragma GCC unroll 8
  for (int i = 0; i < G; ++i) acc[i] = bias;
  for (int ky = 0; ky < k; ++ky) {
    const uint8_t* row = in.pixel(oy * g.stride - g.pad_top + ky, x0 - g.pad_left);
    for (int kx = 0; kx < k; ++kx) {
      const uint8_t* wtap = pk.weights + (size_t(ky) * l.steps + size_t(kx) * kGroups) * 64;
#pragma GCC unroll 2
      for (int h = 0; h < kHalves; ++h) {
        __m512i w[4];
#pragma GCC unroll 4
        for (int j = 0; j < 4; ++j)
          w[j] = _mm512_broadcast_i32x4(_mm_load_si128(reinterpret_cast<const __m128i*>(wtap + (4 * h + j) * 64)));
#pragma GCC unroll 8
        for (int i = 0; i < G; ++i) {
          const int64_t have = (int64_t(valid) - 4 * i + k - 1 - kx) * CS;  // bytes of this row left from p
          const __m512i x = pixel_quarters<CS>(row + (int64_t(4 * i) + kx) * CS, h, have, pick_half0, pick_half1);
          acc[i] = _mm512_dpbusd_epi32(acc[i], _mm512_shuffle_epi32(x, _MM_PERM_AAAA), w[0]);
          acc[i] = _mm512_dpbusd_epi32(acc[i], _mm512_shuffle_epi32(x, _MM_PERM_BBBB), w[1]);
          acc[i] = _mm512_dpbusd_epi32(acc[i], _mm512_shuffle_epi32(x, _MM_PERM_CCCC), w[2]);
          acc[i] = _mm512_dpbusd_epi32(acc[i], _mm512_shuffle_epi32(x, _MM_PERM_DDDD), w[3]);
        }
      }
    }
  }
  const __m512 scale = _mm512_broadcast_f32x4(_mm_loadu_ps(pk.scale));
  float* dst[4];
  for (int o = 0; o < g.out_c; ++o) dst[o] = out.planes[o] + int64_t(oy) * out.row_stride + x0;
  // 4 accumulators = 16 pixels: transpose lanes (q, o) of 4 vectors into one 16-pixel vector per head.
  const __m512i gather_head = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
  int i = 0;
  for (; i + 4 <= G && 4 * (i + 4) <= valid && g.out_c == 4; i += 4) {
    __m512 v[4];
    for (int t = 0; t < 4; ++t) v[t] = _mm512_mul_ps(_mm512_cvtepi32_ps(acc[i + t]), scale);
    // h01: heads 0 (low half) and 1 (high half) of pixels 0..7; likewise for pixels 8..15 and heads 2, 3.
    const __m512i two = _mm512_set1_epi32(2);
    const __m512 h01_lo = _mm512_permutex2var_ps(v[0], gather_head, v[1]);
    const __m512 h01_hi = _mm512_permutex2var_ps(v[2], gather_head, v[3]);
    const __m512 h23_lo = _mm512_permutex2var_ps(v[0], _mm512_add_epi32(gather_head, two), v[1]);
    const __m512 h23_hi = _mm512_permutex2var_ps(v[2], _mm512_add_epi32(gather_head, two), v[3]);
    _mm512_storeu_ps(dst[0] + 4 * i, _mm512_shuffle_f32x4(h01_lo, h01_hi, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_storeu_ps(dst[1] + 4 * i, _mm512_shuffle_f32x4(h01_lo, h01_hi, _MM_SHUFFLE(3, 2, 3, 2)));
    _mm512_storeu_ps(dst[2] + 4 * i, _mm512_shuffle_f32x4(h23_lo, h23_hi, _MM_SHUFFLE(1, 0, 1, 0)));
    _mm512_storeu_ps(dst[3] + 4 * i, _mm512_shuffle_f32x4(h23_lo, h23_hi, _MM_SHUFFLE(3, 2, 3, 2)));
  }
  for (; i < G; ++i) {
    alignas(64) float v[16];
    _mm512_store_ps(v, _mm512_mul_ps(_mm512_cvtepi32_ps(acc[i]), scale));
    for (int q = 0; q < 4 && 4 * i + q < valid; ++q)
      for (int o = 0; o < g.out_c; ++o) dst[o][4 * i + q] = v[4 * q + o];
  }
}

using HeadsTileFn = void (*)(const ConvGeometry&, const PackedView<Avx512Vnni>&, const PackLayout<Avx512Vnni>&,
                             const ActivationView&, int, int, int, const FloatPlanes&);
template <int CS, int... Gs>
constexpr auto make_heads_table(std::integer_sequence<int, Gs...>) {
  struct Table {
    HeadsTileFn fn[sizeof...(Gs) + 1];
  };
  return Table{{nullptr, &heads_tile<CS, Gs + 1>...}};
}
constexpr auto kHeadsTiles16 = make_heads_table<16>(std::make_integer_sequence<int, kHeadGroups>{});
constexpr auto kHeadsTiles32 = make_heads_table<32>(std::make_integer_sequence<int, kHeadGroups>{});

void heads_4x4(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
               int row_begin, int row_end, void* scratch) {
  if (g.out_c > 4 || (in.pixel_stride != 16 && in.pixel_stride != 32) || g.stride != 1) {
    simd_heads<Avx512Vnni>(g, packed, in, out, row_begin, row_end, scratch);
    return;
  }
  const PackLayout<Avx512Vnni> l(g, false);
  const PackedView<Avx512Vnni> pk(l, packed);
  for (int oy = row_begin; oy < row_end; ++oy)
    for (int x = 0; x < g.out_w;) {
      const int left = g.out_w - x, groups = std::min(kHeadGroups, (left + 3) / 4);
      const int valid = std::min(left, 4 * groups);
      const HeadsTileFn tile = in.pixel_stride == 16 ? kHeadsTiles16.fn[groups] : kHeadsTiles32.fn[groups];
      tile(g, pk, l, in, oy, x, valid, out);
      x += valid;
    }
}

}  // namespace
}  // namespace grconv::kernels::int8

GRCONV_DEFINE_INT8_SIMD_KERNELS(avx512vnni, Avx512Vnni, heads_4x4)
