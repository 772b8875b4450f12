#pragma once
// The packed-weight blob of the SIMD engine (conv_simd_impl.hpp): its layout, a pure function of the geometry
// (PackLayout, so pack, run and sizes agree), the view a run reads it through (PackedView), and simd_pack, which
// writes the weights in the order the tiles read them, the zero point folded into the bias, then the
// per-channel requantization parameters and the flags by which the output stage picks its variant.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

inline constexpr size_t align64(size_t n) { return (n + 63) / 64 * 64; }

// Largest right shift of the fused ReLU output stage (store_block_relu): the zero point · 2^(31 + shift) it adds
// to the 64-bit product must stay below 2^62.
inline constexpr int kFusedMaxRight = 22;

// ---- Packed-weight layout (a pure function of the geometry, so pack, run and sizes agree) ----------------

template <class T>
struct PackLayout {
  int lanes = T::kLanes;
  int cs = 0;              // channel_stride(in_c)
  int taps = 0;            // kernel rows = kernel columns per (sub-)kernel: k, or ceil(k / s) when transposed
  int subs = 1;            // sub-kernels: 1, or s² when transposed (index ry · s + rx)
  int steps = 0;           // dot steps per kernel row: taps · cs / kStepChannels
  int blocks = 0;          // output channel blocks of kLanes
  int oc_padded = 0;       // blocks · kLanes
  size_t step_bytes = 0;   // weight bytes of one (block, step): kLanes · kStepChannels · kElemBytes
  size_t block_bytes = 0;  // one block of one sub-kernel: taps · steps · step_bytes
  size_t sub_bytes = 0;    // all blocks of one sub-kernel
  size_t weight_bytes = 0;
  // int32 parameter arrays of oc_padded entries each, after the weights:
  //   bias[subs] (zero point folded in), multiplier, left, right, round_mask, round_threshold, then float
  //   scale; finally one int32 flag word (1 when some channel needs a left shift).
  size_t params_offset = 0;
  size_t total_bytes = 0;

  PackLayout(const ConvGeometry& g, bool transposed) {
    cs = channel_stride(g.in_c);
    taps = transposed ? (g.kernel + g.stride - 1) / g.stride : g.kernel;
    subs = transposed ? g.stride * g.stride : 1;
    steps = taps * cs / T::kStepChannels;
    blocks = (g.out_c + T::kLanes - 1) / T::kLanes;
    oc_padded = blocks * T::kLanes;
    step_bytes = size_t(T::kLanes) * T::kStepChannels * T::kElemBytes;
    block_bytes = size_t(taps) * steps * step_bytes;
    sub_bytes = size_t(blocks) * block_bytes;
    weight_bytes = align64(size_t(subs) * sub_bytes);
    params_offset = weight_bytes;
    total_bytes = align64(params_offset + (size_t(subs) + 6) * oc_padded * 4 + 4);
  }
};

template <class T>
struct PackedView {
  const uint8_t* weights;
  const int32_t* bias;  // [subs][oc_padded]
  const int32_t* multiplier;
  const int32_t* left;
  const int32_t* right;
  const int32_t* round_mask;
  const int32_t* round_threshold;
  const float* scale;
  bool any_left_shift;
  bool int_min_multiplier;  // some multiplier is INT32_MIN: the high multiply must saturate
  bool right_shifts_only;   // every channel shifts right by 1..kFusedMaxRight (store_block_relu applies)

  PackedView(const PackLayout<T>& l, const void* packed) {
    const auto* base = static_cast<const uint8_t*>(packed);
    weights = base;
    bias = reinterpret_cast<const int32_t*>(base + l.params_offset);
    multiplier = bias + size_t(l.subs) * l.oc_padded;
    left = multiplier + l.oc_padded;
    right = left + l.oc_padded;
    round_mask = right + l.oc_padded;
    round_threshold = round_mask + l.oc_padded;
    scale = reinterpret_cast<const float*>(round_threshold + l.oc_padded);
    const int32_t flags = reinterpret_cast<const int32_t*>(scale + l.oc_padded)[0];
    any_left_shift = (flags & 1) != 0;
    int_min_multiplier = (flags & 2) != 0;
    right_shifts_only = (flags & 4) != 0;
  }
};

template <class T>
size_t simd_packed_size(const ConvGeometry& g, bool transposed) {
  return PackLayout<T>(g, transposed).total_bytes;
}

// Weight of output channel o, input channel i, for sub-kernel (ry, rx) tap (dy, dx); 0 outside the kernel.
inline int32_t source_weight(const ConvGeometry& g, const ConvParams& p, bool transposed, int taps, int ry, int rx,
                             int dy, int dx, int o, int i) {
  if (o >= g.out_c || i >= g.in_c) return 0;
  int ky = dy, kx = dx;
  if (transposed) {
    // Sub-kernel row dy reads input row q − (taps − 1) + dy, i.e. kernel row ry + s · (taps − 1 − dy).
    ky = ry + g.stride * (taps - 1 - dy);
    kx = rx + g.stride * (taps - 1 - dx);
    if (ky >= g.kernel || kx >= g.kernel) return 0;
  }
  return p.weights[((int64_t(o) * g.kernel + ky) * g.kernel + kx) * g.in_c + i];
}

// Traits with `kChannelMajorSteps = true` take a step's weights channel by channel, [e][lane] (the lanes of
// one input channel form a vector: aarch64 smlal by element), the others lane by lane, [lane][e].
template <class T>
inline constexpr bool channel_major_steps = requires {
  requires T::kChannelMajorSteps;
};

template <class T>
void simd_pack(const ConvGeometry& g, const ConvParams& p, bool transposed, void* packed) {
  const PackLayout<T> l(g, transposed);
  auto* base = static_cast<uint8_t*>(packed);
  std::memset(base, 0, l.total_bytes);
  const int s = transposed ? g.stride : 1;
  auto* bias = reinterpret_cast<int32_t*>(base + l.params_offset);
  for (int ry = 0; ry < s; ++ry)
    for (int rx = 0; rx < s; ++rx) {
      const int sub = ry * s + rx;
      uint8_t* wsub = base + size_t(sub) * l.sub_bytes;
      for (int b = 0; b < l.blocks; ++b)
        for (int dy = 0; dy < l.taps; ++dy)
          for (int j = 0; j < l.steps; ++j) {
            uint8_t* dst = wsub + size_t(b) * l.block_bytes + (size_t(dy) * l.steps + j) * l.step_bytes;
            const int first = j * T::kStepChannels;  // position along the kernel row, in channels
            for (int lane = 0; lane < T::kLanes; ++lane)
              for (int e = 0; e < T::kStepChannels; ++e) {
                const int dx = (first + e) / l.cs, i = (first + e) % l.cs;
                const int32_t w = source_weight(g, p, transposed, l.taps, ry, rx, dy, dx, b * T::kLanes + lane, i);
                const size_t at = channel_major_steps<T> ? size_t(e) * T::kLanes + lane
                                                         : size_t(lane) * T::kStepChannels + e;
                if constexpr (T::kElemBytes == 1) {
                  dst[at] = uint8_t(int8_t(w));
                } else {
                  const int16_t w16 = int16_t(w);
                  std::memcpy(dst + 2 * at, &w16, 2);
                }
              }
          }
      // bias − zero_point · Σw over every tap the sub-kernel reads (padding reads the zero point).
      for (int o = 0; o < l.oc_padded; ++o) {
        int32_t sum = 0;
        for (int dy = 0; dy < l.taps; ++dy)
          for (int dx = 0; dx < l.taps; ++dx)
            for (int i = 0; i < g.in_c; ++i) sum += source_weight(g, p, transposed, l.taps, ry, rx, dy, dx, o, i);
        const int32_t b0 = (o < g.out_c && p.bias) ? p.bias[o] : 0;
        bias[size_t(sub) * l.oc_padded + o] = b0 - p.input_zero_point * sum;
      }
    }
  int32_t* mult = bias + size_t(l.subs) * l.oc_padded;
  int32_t* left = mult + l.oc_padded;
  int32_t* right = left + l.oc_padded;
  int32_t* mask = right + l.oc_padded;
  int32_t* threshold = mask + l.oc_padded;
  auto* scale = reinterpret_cast<float*>(threshold + l.oc_padded);
  int32_t any_left = 0, int_min = 0, right_only = 1;
  for (int o = 0; o < l.oc_padded; ++o) {
    const bool real = o < g.out_c;
    mult[o] = real && p.multiplier ? p.multiplier[o] : 0;
    const int32_t shift = real && p.shift ? p.shift[o] : 0;
    left[o] = shift > 0 ? shift : 0;
    right[o] = shift > 0 ? 0 : -shift;
    mask[o] = int32_t((int64_t(1) << right[o]) - 1);
    threshold[o] = mask[o] >> 1;
    scale[o] = real && p.output_scale ? p.output_scale[o] : 0.0f;
    any_left |= left[o] > 0;
    int_min |= mult[o] == std::numeric_limits<int32_t>::min();
    if (real) right_only &= right[o] >= 1 && right[o] <= kFusedMaxRight;
  }
  reinterpret_cast<int32_t*>(scale + l.oc_padded)[0] = any_left | (int_min << 1) | (right_only << 2);
}

}  // namespace
}  // namespace grconv::kernels::int8
