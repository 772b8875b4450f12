#pragma once
// The int8 operations of GR-ConvNet: data layouts and exact semantics, written once. The scalar reference
// (int8_ref.cpp) is the specification; every ISA kernel registered in dispatch.hpp must produce the same
// bytes (and, for the heads, the same float bits) for every input. Derivation and choices:
// docs/quantization.md.
//
// ACTIVATIONS (ActivationView): uint8, HWC (batch 1), one scale and one zero point per tensor
// (real = scale · (q − zero_point)). Channels are padded to channel_stride(c) (a multiple of 4, so a
// pixel's channels are whole 32-bit groups for vpdpbusd/sdot); the padded channels always hold the zero
// point. Around the h × w interior there is a halo of `halo` pixels on every side that also holds the
// zero point: a kernel may read it instead of testing bounds (the executor sizes it with input_halo()
// and refills it each frame). In addition kActivationGuardBytes readable bytes lie before the first and
// after the last halo byte, so a kernel may over-read that far (the values there are unspecified and
// must not change any result). Kernels write only the interior and only channels [0, c).
//
// WEIGHTS (ConvParams, before packing): int8 symmetric per output channel, values in [−127, 127] (never
// −128), layout [out_c][k][k][in_c] ("OHWI"). For a plain convolution w[o][ky][kx][i] multiplies input
// (oy·s − pad_top + ky, ox·s − pad_left + kx, i). For a transposed convolution w[o][ky][kx][i] is
// PyTorch's weight[i][o][ky][kx]: input (iy, ix, i) contributes to output (iy·s − pad_top + ky,
// ix·s − pad_left + kx, o). Each ISA packs ConvParams into its own blob at load (pack functions in the
// dispatch table); the run functions take only that blob.
//
// ACCUMULATION: acc[o] = bias[o] + Σ (x − input_zero_point) · w over the taps that fall inside the input
// (taps outside contribute nothing, i.e. the input is padded with its zero point). Exact int32: with
// |w| ≤ 127 and |x − z| ≤ 255 no sum in this network comes near 2^31 (the quantizer checks the bound per
// channel), so ANY summation order gives the same result — SIMD kernels may fold −z·Σw into the bias at
// pack time, split a transposed conv into sub-pixel convs, reorder taps, etc.
//
// OUTPUT STAGE (OutputStage; fixed_point.hpp for the primitives), per output element of channel o:
//   without residual:  v = multiply_by_quantized_multiplier(acc, multiplier[o], shift[o]) + zero_point
//   with residual r (same h, w, c as the output, its own zero point r.zero_point):
//        t = multiply_by_quantized_multiplier(acc, multiplier[o], shift[o])
//          + multiply_by_quantized_multiplier(r − r.zero_point, residual_multiplier, residual_shift)
//        v = rounding_divide_by_pot(t, kResidualFineBits) + zero_point
//      (both terms are in units of 2^-kResidualFineBits output steps, so the sum is rounded once; the
//       quantizer encodes that factor into the multipliers; plain int32 addition: the quantizer
//       guarantees |each term| < 2^30)
//   out = uint8(clamp(v, clamp_min, clamp_max)); ReLU is clamp_min = zero_point. 0 ≤ clamp_min ≤
//   clamp_max ≤ 255.
//
// HEADS: one convolution with out_c = 4 (pos, cos, sin, width) dequantized straight to float (in
// GR-ConvNet it is heads ∘ conv6, both linear, composed by the quantizer: 10×10, padding 4, over conv5):
//   out[o][y][x] = float(acc[o]) · output_scale[o]   (int32 → float rounds to nearest even, then one
//   float32 multiply: cvtdq2ps + mulps give the same bits).
//
// INPUT: float32 CHW [c][h][w] → ActivationView: per channel c, t = x · inv_scale[c] (float32 multiply),
//   t = min(max(t, −kInputClamp), kInputClamp), q = nearbyint(t) (round half to even, the default mode
//   that cvtps2dq uses), out = clamp(q + zero_point, 0, 255). Per-channel scales with one shared zero
//   point: the scales are folded into conv1's weights by the quantizer.
//
// THREADING: every run function computes output rows [row_begin, row_end) only, so the executor can split
// a layer across threads by rows; results never depend on the split. `scratch` is scratch_size(g)
// bytes, 64-byte aligned, private to the calling thread for the duration of the call.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/int8/fixed_point.hpp"

namespace grconv::kernels::int8 {

inline constexpr int kChannelAlign = 4;
inline constexpr int kActivationGuardBytes = 64;
inline constexpr int kResidualFineBits = 8;
inline constexpr int kMaxChannels = 1024;  // per tensor; validated at load
inline constexpr int kMaxHeads = 8;
inline constexpr float kInputClamp = 65536.0f;

inline constexpr int channel_stride(int c) { return (c + kChannelAlign - 1) / kChannelAlign * kChannelAlign; }

struct ActivationView {
  uint8_t* data = nullptr;  // element (y = 0, x = 0, channel 0) of the interior
  int h = 0, w = 0, c = 0;
  int pixel_stride = 0;    // bytes between horizontally adjacent pixels; == channel_stride(c)
  int64_t row_stride = 0;  // bytes between rows; ≥ (w + 2·halo) · pixel_stride
  int halo = 0;            // pixels of zero point readable on every side of the interior
  int32_t zero_point = 0;

  uint8_t* pixel(int y, int x) const { return data + int64_t(y) * row_stride + int64_t(x) * pixel_stride; }
};

// Geometry of one convolution (plain or transposed). Square kernels and strides. For a plain convolution
// out_h = (in_h + pad_top + pad_bottom − k) / s + 1 with the bottom/right padding implied by out_h/out_w;
// for a transposed one pad_top/pad_left are PyTorch's `padding` and out_h/out_w imply output_padding.
struct ConvGeometry {
  int in_h = 0, in_w = 0, in_c = 0;
  int out_h = 0, out_w = 0, out_c = 0;
  int kernel = 1, stride = 1;
  int pad_top = 0, pad_left = 0;
};

// Quantized parameters of one layer as the quantizer produces them (layout-neutral; see the top).
struct ConvParams {
  const int8_t* weights = nullptr;      // [out_c][k][k][in_c]
  const int32_t* bias = nullptr;        // [out_c], units of the accumulator
  const int32_t* multiplier = nullptr;  // [out_c] (conv / transposed conv; unused by the heads)
  const int32_t* shift = nullptr;       // [out_c]
  const float* output_scale = nullptr;  // [out_c] (heads only)
  int32_t input_zero_point = 0;         // the zero point of the input this layer will see
};

struct OutputStage {
  int32_t zero_point = 0;
  int32_t clamp_min = 0, clamp_max = 255;
  const ActivationView* residual = nullptr;  // fused residual add (null: none)
  int32_t residual_multiplier = 0;
  int32_t residual_shift = 0;
};

// Float output planes of the heads: plane o, row y, column x at planes[o][y · row_stride + x].
struct FloatPlanes {
  float* planes[kMaxHeads] = {};
  int64_t row_stride = 0;  // in floats
};

// The value of one output element (the formulas at the top, for kernels and tests alike).
inline uint8_t output_stage(int32_t acc, int32_t multiplier, int32_t shift, const OutputStage& s) {
  const int32_t v = multiply_by_quantized_multiplier(acc, multiplier, shift) + s.zero_point;
  return uint8_t(v < s.clamp_min ? s.clamp_min : v > s.clamp_max ? s.clamp_max : v);
}
inline uint8_t output_stage_residual(int32_t acc, int32_t multiplier, int32_t shift, uint8_t residual,
                                     const OutputStage& s) {
  const int32_t t = multiply_by_quantized_multiplier(acc, multiplier, shift) +
                    multiply_by_quantized_multiplier(int32_t(residual) - s.residual->zero_point, s.residual_multiplier,
                                                     s.residual_shift);
  const int32_t v = rounding_divide_by_pot(t, kResidualFineBits) + s.zero_point;
  return uint8_t(v < s.clamp_min ? s.clamp_min : v > s.clamp_max ? s.clamp_max : v);
}
inline uint8_t quantize_input_value(float x, float inv_scale, int32_t zero_point) {
  float t = x * inv_scale;
  t = t < -kInputClamp ? -kInputClamp : t > kInputClamp ? kInputClamp : t;
  const int32_t v = int32_t(std::nearbyint(t)) + zero_point;
  return uint8_t(v < 0 ? 0 : v > 255 ? 255 : v);
}

// Smallest halo the input of this layer needs so that every tap a kernel may read lies inside the
// interior or the halo (plain: the padding, including the implied bottom/right; transposed: the input
// positions a stride-1 sub-pixel decomposition reads).
int input_halo(const ConvGeometry& g, bool transposed);

// Empty string when the geometry is consistent (sizes, kernel, stride, padding, channel limits), else
// what is wrong. The executor checks every layer at load; kernels trust it.
const char* check_geometry(const ConvGeometry& g, bool transposed);

// ---- Scalar reference (the specification; also the `scalar` entries of the dispatch table) ----
// Reference packing: a header-free copy of ConvParams: weights [out_c][k][k][channel_stride(in_c)]
// (zero in the padded channels), then bias, multiplier, shift (int32 each), then output_scale (float).
size_t ref_packed_size(const ConvGeometry& g);
void ref_pack(const ConvGeometry& g, const ConvParams& p, void* packed);
size_t ref_scratch_size(const ConvGeometry& g);  // 0

void conv_ref(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
              const ActivationView& out, int row_begin, int row_end, void* scratch);
void conv_transpose_ref(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& stage,
                        const ActivationView& out, int row_begin, int row_end, void* scratch);
void heads_ref(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
               int row_begin, int row_end, void* scratch);
// input: float [in.c][in.h][in.w]; writes interior rows [row_begin, row_end), channels [0, c).
void quantize_input_ref(const float* input, const float* inv_scale, const ActivationView& out, int row_begin,
                        int row_end);

}  // namespace grconv::kernels::int8
