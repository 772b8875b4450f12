#pragma once
// The direct-convolution engine shared by the SIMD int8 kernels (AVX-512 VNNI, AVX-VNNI, AVX2, NEON, NEON dotprod,
// NEON i8mm). Included ONLY by conv_<isa>.cpp, which defines the vector traits `T`, and by the headers of its
// special paths (heads_pixel_lanes.hpp, conv_usmmla_neon.hpp); everything here lives in an anonymous
// namespace, so the same templates compiled with different -m flags in different translation units never
// merge at link time (no ODR clash, no AVX-512 code leaking into the AVX2 path).
//
// Scheme (the same for every op): one accumulator vector holds T::kLanes output channels of one output
// pixel. A tile is OCB channel blocks × P pixels of one output row, all in registers. For every kernel row
// and every "step" of T::kStepChannels input channels along the kernel row (the taps of a kernel row are
// adjacent pixels, so a kernel row is one contiguous run of k · channel_stride bytes in HWC), the tile loads
// OCB weight vectors once and broadcasts one 32-bit activation group per pixel:
//     acc[b][p] += dot(broadcast(x[p] + 4·j), w[b][ky][j])
// Padding is read from the zero-point halo instead of being tested for, and its contribution is cancelled
// exactly by folding −zero_point · Σw into the bias at pack time (all int32 sums are exact, int8_ops.hpp).
// Transposed convolutions (stride s) become s² stride-1 sub-pixel convolutions of ceil(k/s)² taps whose
// outputs are s pixels apart. The output stage (requantize, zero point, clamp, optional residual) runs on
// the accumulators before they leave the registers; the heads convert to float instead.
//
// Traits interface (see conv_avx512vnni.cpp for the reference definition):
//   kLanes, kStepChannels, kElemBytes (1: u8 activations, 2: activations widened to int16 in scratch),
//   kMaxP1 / kMaxP2 (tile widths with 1 / 2 channel blocks), V, zero(), load_w(p), bcast(p), dot(acc, x, w),
//   load(p) / set1(v) / add / sub / max / min, srdhm(a, b), srdhm_unsaturated(a, b) (b ≠ INT32_MIN),
//   rdbp(x, exponent, mask, threshold_base), shift_left(x, count) (one count for all lanes),
//   sat_left_shift(x, left), cvt_f32_mul(acc, scale_ptr, out_floats), store_u8(dst, v, n),
//   load_u8(src, n), widen_row(dst_i16, src_u8, bytes). Optional: kOutOfLineStage (store_block instead of the
//   output stage unrolled in the tile; AVX-512), and (aarch64) load_quad(p), rebias_quad(x), dot_lane<L>(acc, x, w)
//   (has_quad_steps), kChannelMajorSteps (simd_pack).
//
// The engine's parts, one concern each, composed here:
//   conv_simd_packing.hpp     the packed-weight layout (PackLayout, PackedView) and simd_pack
//   conv_simd_tile_args.hpp   what a tile is given (Epilogue, TileArgs)
//   conv_simd_output.hpp      the vector fixed point and the output stage (store_tile, store_block*)
//   conv_simd_neon_loops.hpp  aarch64: the quad-step interface and schedule attribute, the tap-pair heads tile
//   conv_simd_tiles.hpp       conv_tile (broadcast steps; quad steps on aarch64), conv_tile_kw (AVX-512), the tables
//   conv_simd_rows.hpp        the row drivers, the input rows, the conv / heads / transposed-conv ops
// This file adds what the ISA files take from the engine: input quantization, the lane-by-lane fixed point
// (tests), and the kernel-set entries (simd_conv_op<T>, ...).
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "kernels/int8/conv_simd_output.hpp"
#include "kernels/int8/conv_simd_packing.hpp"
#include "kernels/int8/conv_simd_rows.hpp"
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/fixed_point.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

// ---- Input quantization (float CHW → u8 HWC) -----------------------------------------------------------------

// kLanes pixels at a time when the output pixel is one 32-bit group (channel_stride 4: the 1-, 3- and
// 4-channel network inputs) and the traits support that channel count; the row tail and every other case
// use the scalar reference, which is the same function of each element.
template <class T>
void simd_quantize_input(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,
                         int row_end) {
  if (out.pixel_stride != 4 || !T::quantize_supports(out.c)) {
    quantize_input_ref(input, inv_scale, out, row_begin, row_end);
    return;
  }
  const int64_t plane = int64_t(out.h) * out.w;
  for (int y = row_begin; y < row_end; ++y) {
    const float* src = input + int64_t(y) * out.w;
    int x = 0;
    for (; x + T::kLanes <= out.w; x += T::kLanes)
      T::quantize_pixels(src + x, plane, out.c, inv_scale, out.zero_point, out.pixel(y, x));
    for (; x < out.w; ++x) {
      uint8_t* dst = out.pixel(y, x);
      for (int c = 0; c < out.c; ++c) dst[c] = quantize_input_value(src[c * plane + x], inv_scale[c], out.zero_point);
    }
  }
}

// ---- Lane-by-lane entry points of the vector fixed point (tests) --------------------------------------------

template <class T>
void simd_srdhm_array(const int32_t* a, const int32_t* b, int32_t* out, size_t n) {
  for (size_t i = 0; i + T::kLanes <= n; i += T::kLanes) T::store(out + i, T::srdhm(T::load(a + i), T::load(b + i)));
  for (size_t i = n / T::kLanes * T::kLanes; i < n; ++i) out[i] = saturating_rounding_doubling_high_mul(a[i], b[i]);
}

template <class T>
void simd_rdbp_array(const int32_t* x, const int32_t* exponent, int32_t* out, size_t n) {
  for (size_t i = 0; i + T::kLanes <= n; i += T::kLanes) {
    alignas(64) int32_t mask[T::kLanes], threshold[T::kLanes];
    for (int k = 0; k < T::kLanes; ++k) {
      mask[k] = int32_t((int64_t(1) << exponent[i + k]) - 1);
      threshold[k] = mask[k] >> 1;
    }
    T::store(out + i, T::rdbp(T::load(x + i), T::load(exponent + i), T::load(mask), T::load(threshold)));
  }
  for (size_t i = n / T::kLanes * T::kLanes; i < n; ++i) out[i] = rounding_divide_by_pot(x[i], exponent[i]);
}

template <class T>
void simd_mbqm_array(const int32_t* x, const int32_t* multiplier, const int32_t* shift, int32_t* out, size_t n) {
  for (size_t i = 0; i + T::kLanes <= n; i += T::kLanes) {
    alignas(64) int32_t left[T::kLanes], right[T::kLanes], mask[T::kLanes], threshold[T::kLanes];
    for (int k = 0; k < T::kLanes; ++k) {
      const int32_t s = shift[i + k];
      left[k] = s > 0 ? s : 0;
      right[k] = s > 0 ? 0 : -s;
      mask[k] = int32_t((int64_t(1) << right[k]) - 1);
      threshold[k] = mask[k] >> 1;
    }
    T::store(out + i, requantize<T, true>(T::load(x + i), T::load(multiplier + i), T::load(left), T::load(right),
                                          T::load(mask), T::load(threshold)));
  }
  for (size_t i = n / T::kLanes * T::kLanes; i < n; ++i)
    out[i] = multiply_by_quantized_multiplier(x[i], multiplier[i], shift[i]);
}

// ---- Kernel-set entries from the traits (dispatch.hpp): conv_<isa>.cpp builds its set from these -----------

template <class T>
size_t simd_conv_packed_size(const ConvGeometry& g) {
  return simd_packed_size<T>(g, false);
}
template <class T>
void simd_conv_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  simd_pack<T>(g, p, false, packed);
}
template <class T>
size_t simd_conv_scratch_size(const ConvGeometry& g) {
  return simd_scratch_size<T>(g, false);
}
template <class T>
size_t simd_conv_transpose_packed_size(const ConvGeometry& g) {
  return simd_packed_size<T>(g, true);
}
template <class T>
void simd_conv_transpose_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  simd_pack<T>(g, p, true, packed);
}
template <class T>
size_t simd_conv_transpose_scratch_size(const ConvGeometry& g) {
  return simd_scratch_size<T>(g, true);
}

template <class T>
constexpr ConvOp simd_conv_op(const char* name) {
  return {name, simd_conv_packed_size<T>, simd_conv_pack<T>, simd_conv_scratch_size<T>, simd_conv<T>};
}
template <class T>
constexpr ConvOp simd_conv_transpose_op(const char* name) {
  return {name, simd_conv_transpose_packed_size<T>, simd_conv_transpose_pack<T>, simd_conv_transpose_scratch_size<T>,
          simd_conv_transpose<T>};
}
// The heads through the engine: packed as a plain convolution, float out.
template <class T>
constexpr HeadsOp simd_heads_op(const char* name) {
  return {name, simd_conv_packed_size<T>, simd_conv_pack<T>, simd_conv_scratch_size<T>, simd_heads<T>};
}
template <class T>
constexpr FixedPointArrays simd_fixed_point_arrays() {
  return {simd_srdhm_array<T>, simd_rdbp_array<T>, simd_mbqm_array<T>};
}

}  // namespace
}  // namespace grconv::kernels::int8
