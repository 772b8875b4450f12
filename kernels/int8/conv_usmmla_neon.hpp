#pragma once
// The matrix-multiply (USMMLA, ARMv8.6-A I8MM) convolution path of the neon_i8mm kernels: plain and sub-pixel
// transposed convolutions with at least 8 input channels. Included ONLY by conv_neon_i8mm.cpp, after
// conv_simd_impl.hpp and the usdot traits T (whose packed parameters, output stage and fallback it shares);
// internal linkage like the engine.
//
// usmmla Vd.4S += A · Bᵀ with A = Vn as 2 rows × 8 u8 and B = Vm as 2 rows × 8 s8: 32 MACs per instruction
// (usdot: 16). Mapping: the rows of A are 2 output pixels (8 consecutive bytes of the kernel row each, one
// 64-bit load per pixel), the rows of B are 2 output channels (their 8 weights for those bytes, packed), so one
// accumulator holds [p0·o0, p0·o1, p1·o0, p1·o1]. The main tile is P ≤ 6 pixels × 16 output channels (8
// channel pairs of two consecutive 8-channel blocks): per 8-byte step P 64-bit activation loads and 8 weight
// loads feed 8 · P/2 usmmla, 24 at P = 6, so each loaded register feeds 3 or 8 usmmla (the 8-channel tile's
// 4 · P/2 = 16 took 4 + 8 loads, and a single-load-pipe core is load-bound there). Where fewer than 13
// channels are left the tile is P ≤ 8 pixels × 8 channels (4 pairs), or 2 pairs for a tail of ≤ 4 channels.
//
// As in the engine, a kernel row is one contiguous run of k · channel_stride bytes (the taps of a kernel row
// are adjacent pixels); it is cut into ceil(k · cs / 8) steps of 8 bytes. Weights are zero for the padded
// channels and past the end of the run, so the up to 4 bytes a last step reads beyond the run (the next
// pixel, the next row's halo, or the activation guard bytes) and the padded channels (the zero point)
// contribute exactly nothing, and the engine's bias fold −zero_point · Σw over the real channels of every tap
// cancels the halo reads as before. An odd pixel count duplicates the last pixel's address into the unused
// row of A, so nothing is read outside the pixels the usdot engine reads (plus those ≤ 4 bytes).
//
// Output: trn1/trn2 on 64-bit halves turn two accumulators [p0o0 p0o1 p1o0 p1o1], [p0o2 p0o3 p1o2 p1o3] into
// the per-pixel vectors [p0o0..p0o3], [p1o0..p1o3]; the bias is added there and the engine's store_tile does
// the rest (requantize, residual, zero point, clamp, store of the valid channels), so the output stage is
// literally the one the usdot path runs.
//
// Packed blob: [weights: sub][block of 8 channels][kernel row][step][channel pair][2 channels][8 bytes],
// 64-byte aligned][the parameter section of the engine's blob for the same geometry (folded biases per
// sub-kernel, multipliers, shifts, flags), copied from simd_pack so both paths requantize identically].
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace grconv::kernels::int8 {
namespace {

// USMMLA applies from 8 input channels (one whole 8-byte step per pixel); conv1's 4 channels stay on usdot.
inline bool usmmla_applies(const ConvGeometry& g) { return g.in_c >= 8; }

inline constexpr int kMmlaBlock = 8;          // output channels per tile (4 pairs)
inline constexpr int kMmlaStepBytes = 8;      // input bytes per usmmla row
inline constexpr int kMmlaMaxPixels = 8;      // 16 accumulators + 4 weights + activation rows fit 32 registers
inline constexpr int kMmlaWideMaxPixels = 6;  // 16 channels: 24 accumulators + 3 activation rows + weights
inline constexpr size_t kMmlaStepPack = 64;   // packed weight bytes of one (block, step): 4 pairs × 16 bytes

template <class T>
struct MmlaLayout {
  int cs = 0, taps = 0, subs = 1;
  int steps = 0;   // 8-byte steps per kernel row: ceil(taps · cs / 8)
  int blocks = 0;  // blocks of 8 output channels
  size_t block_bytes = 0, sub_bytes = 0, weight_bytes = 0;
  PackLayout<T> engine;  // the engine's layout of the same geometry, its parameter section moved after ours

  MmlaLayout(const ConvGeometry& g, bool transposed) : engine(g, transposed) {
    cs = channel_stride(g.in_c);
    taps = engine.taps;
    subs = engine.subs;
    steps = (taps * cs + kMmlaStepBytes - 1) / kMmlaStepBytes;
    blocks = (g.out_c + kMmlaBlock - 1) / kMmlaBlock;
    block_bytes = size_t(taps) * steps * kMmlaStepPack;
    sub_bytes = size_t(blocks) * block_bytes;
    weight_bytes = align64(size_t(subs) * sub_bytes);
    const size_t params_bytes = engine.total_bytes - engine.params_offset;
    engine.params_offset = weight_bytes;
    engine.total_bytes = weight_bytes + params_bytes;
  }
  size_t total_bytes() const { return engine.total_bytes; }
};

template <class T>
size_t usmmla_packed_size(const ConvGeometry& g, bool transposed) {
  return MmlaLayout<T>(g, transposed).total_bytes();
}

template <class T>
void usmmla_pack(const ConvGeometry& g, const ConvParams& p, bool transposed, void* packed) {
  const MmlaLayout<T> l(g, transposed);
  auto* base = static_cast<uint8_t*>(packed);
  std::memset(base, 0, l.total_bytes());
  const int s = transposed ? g.stride : 1;
  for (int ry = 0; ry < s; ++ry)
    for (int rx = 0; rx < s; ++rx) {
      uint8_t* wsub = base + size_t(ry * s + rx) * l.sub_bytes;
      for (int b = 0; b < l.blocks; ++b)
        for (int dy = 0; dy < l.taps; ++dy)
          for (int j = 0; j < l.steps; ++j) {
            uint8_t* dst = wsub + size_t(b) * l.block_bytes + (size_t(dy) * l.steps + j) * kMmlaStepPack;
            for (int c = 0; c < kMmlaBlock; ++c)  // channel pair c / 2, row c % 2 of B
              for (int e = 0; e < kMmlaStepBytes; ++e) {
                const int pos = j * kMmlaStepBytes + e, dx = pos / l.cs, i = pos % l.cs;
                const int32_t w = dx < l.taps
                                      ? source_weight(g, p, transposed, l.taps, ry, rx, dy, dx, b * kMmlaBlock + c, i)
                                      : 0;
                dst[size_t(c) * kMmlaStepBytes + e] = uint8_t(int8_t(w));
              }
          }
    }
  // The parameter section exactly as the engine packs it (bias fold, multipliers, shifts, flags). Load time
  // only, so the temporary blob costs nothing per frame.
  const PackLayout<T> el(g, transposed);
  std::vector<int32_t> engine_blob((el.total_bytes + 3) / 4);
  simd_pack<T>(g, p, transposed, engine_blob.data());
  std::memcpy(base + l.weight_bytes, reinterpret_cast<const uint8_t*>(engine_blob.data()) + el.params_offset,
              el.total_bytes - el.params_offset);
}

// One tile: P pixels (the pixels of A's rows, P odd: the last row repeats) × 2·CP output channels, CP = 8
// spanning two consecutive 8-channel blocks of the pack.
template <class T, int CP, int P, Epilogue E>
GRCONV_SOURCE_ORDER_SCHEDULE void usmmla_tile(const TileArgs& a, const PackedView<T>& pk, const StageParams<T>& sp) {
  using V = typename T::V;
  constexpr int PP = (P + 1) / 2;
  int32x4_t acc[PP][CP];
  int64_t row0[PP], row1[PP];
#pragma GCC unroll 8
  for (int pp = 0; pp < PP; ++pp) {
    row0[pp] = 2 * pp * a.in_pixel_step;
    row1[pp] = (2 * pp + 1 < P ? 2 * pp + 1 : 2 * pp) * a.in_pixel_step;
#pragma GCC unroll 8
    for (int cp = 0; cp < CP; ++cp) acc[pp][cp] = vdupq_n_s32(0);
  }
  for (int ky = 0; ky < a.taps; ++ky) {
    const uint8_t* row = a.in + ky * a.in_row_stride;
    const uint8_t* w = a.weights + size_t(ky) * a.steps * kMmlaStepPack;
    const uint8_t* first[PP];
    const uint8_t* second[PP];
#pragma GCC unroll 8
    for (int pp = 0; pp < PP; ++pp) {
      first[pp] = row + row0[pp];
      second[pp] = row + row1[pp];
    }
    for (int j = 0; j < a.steps; ++j) {
      // A's rows: the first pixel's 8 bytes by ldr d, the second's straight into the upper half (ld1 {v.d}[1]:
      // one load, where two vld1_u8 became ldr d + ldr d + mov v.d[1]). Then the weights one channel pair at a
      // time, each feeding PP usmmla, so the loads interleave with the multiplies; GRCONV_SOURCE_ORDER_SCHEDULE
      // keeps that order (GCC's pre-allocation scheduler hoists all 8 weight loads, and 24 accumulators + 8
      // weights + the rows of A spill).
      uint8x16_t xa[PP];
#pragma GCC unroll 8
      for (int pp = 0; pp < PP; ++pp) {
        uint64_t hi;
        std::memcpy(&hi, second[pp], 8);
        const uint64x2_t lo = vreinterpretq_u64_u8(vcombine_u8(vld1_u8(first[pp]), vdup_n_u8(0)));
        xa[pp] = vreinterpretq_u8_u64(vsetq_lane_u64(hi, lo, 1));
        first[pp] += kMmlaStepBytes;
        second[pp] += kMmlaStepBytes;
      }
#pragma GCC unroll 8
      for (int cp = 0; cp < CP; ++cp) {
        const int8x16_t wv = vld1q_s8(reinterpret_cast<const int8_t*>(w + (cp / 4) * a.block_bytes + (cp % 4) * 16));
#pragma GCC unroll 8
        for (int pp = 0; pp < PP; ++pp) acc[pp][cp] = vusmmlaq_s32(acc[pp][cp], xa[pp], wv);
      }
      w += kMmlaStepPack;
    }
  }
  // [p0o0 p0o1 p1o0 p1o1] + [p0o2 p0o3 p1o2 p1o3] → [p0o0..3], [p1o0..3], plus the bias.
  constexpr int OCB = CP / 2;
  V out[OCB][P];
#pragma GCC unroll 4
  for (int q = 0; q < OCB; ++q) {
    const V bias = T::load(a.bias + q * T::kLanes);
#pragma GCC unroll 8
    for (int pp = 0; pp < PP; ++pp) {
      const int64x2_t lo = vreinterpretq_s64_s32(acc[pp][2 * q]), hi = vreinterpretq_s64_s32(acc[pp][2 * q + 1]);
      out[q][2 * pp] = vaddq_s32(vreinterpretq_s32_s64(vtrn1q_s64(lo, hi)), bias);
      if (2 * pp + 1 < P) out[q][2 * pp + 1] = vaddq_s32(vreinterpretq_s32_s64(vtrn2q_s64(lo, hi)), bias);
    }
  }
  store_tile<T, OCB, P, E>(out, a, pk, sp);
}

template <class T, int CP, Epilogue E>
struct UsmmlaTable {
  static constexpr int kMaxP = CP == 8 ? kMmlaWideMaxPixels : kMmlaMaxPixels;
  static constexpr auto table = make_pixel_table<T, kMaxP>([]<int P>() { return &usmmla_tile<T, CP, P, E>; });
};

// One output row (or one sub-pixel phase of it); the RowJob of the engine, weights in the usmmla layout.
template <class T, Epilogue E>
void usmmla_row(const RowJob& job, const MmlaLayout<T>& l, const PackedView<T>& pk, const StageParams<T>& sp,
                int out_c) {
  TileArgs a = row_tile_args(job, l.block_bytes, out_c);
  for (int b = 0; b < l.blocks;) {
    const int left = out_c - b * kMmlaBlock;
    // 16 channels when the next block is more than a pair-tail; else 8 (4 pairs), or 2 pairs for ≤ 4 channels.
    const int cp = left > kMmlaBlock + kMmlaBlock / 2 ? 8 : left > kMmlaBlock / 2 ? 4 : 2;
    a.weights = job.sub_weights + size_t(b) * l.block_bytes;
    a.bias = job.sub_bias + b * kMmlaBlock;
    a.first_channel = b * kMmlaBlock;
    const int max_p = cp == 8 ? kMmlaWideMaxPixels : kMmlaMaxPixels;
    for (int x = 0; x < job.count;) {
      const int p = even_tile_width(job.count - x, max_p);
      place_u8_tile<E>(a, job, x);
      if (cp == 8) UsmmlaTable<T, 8, E>::table.fn[p](a, pk, sp);
      else if (cp == 4) UsmmlaTable<T, 4, E>::table.fn[p](a, pk, sp);
      else UsmmlaTable<T, 2, E>::table.fn[p](a, pk, sp);
      x += p;
    }
    b += cp == 8 ? 2 : 1;
  }
}

template <class T, Epilogue E>
void usmmla_conv_rows(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
                      const ActivationView& out, int row_begin, int row_end) {
  const MmlaLayout<T> l(g, false);
  const PackedView<T> pk(l.engine, packed);
  const StageParams<T> sp = make_stage_params<T>(st);
  RowJob job{};
  job.taps = l.taps;
  job.steps = l.steps;
  job.sub_weights = pk.weights;
  job.sub_bias = pk.bias;
  job.count = g.out_w;
  job.in_row_stride = in.row_stride;
  job.in_pixel_step = int64_t(g.stride) * in.pixel_stride;
  job.out_pixel_step = out.pixel_stride;
  if constexpr (E == Epilogue::u8_residual) job.residual_pixel_step = st.residual->pixel_stride;
  for (int oy = row_begin; oy < row_end; ++oy) {
    job.in = in.pixel(oy * g.stride - g.pad_top, -g.pad_left);
    job.out = out.pixel(oy, 0);
    if constexpr (E == Epilogue::u8_residual) job.residual = st.residual->pixel(oy, 0);
    usmmla_row<T, E>(job, l, pk, sp, g.out_c);
  }
}

// s² stride-1 sub-pixel convolutions, as conv_transpose_rows in the engine.
template <class T, Epilogue E>
void usmmla_conv_transpose_rows(const ConvGeometry& g, const void* packed, const ActivationView& in,
                                const OutputStage& st, const ActivationView& out, int row_begin, int row_end) {
  const MmlaLayout<T> l(g, true);
  const PackedView<T> pk(l.engine, packed);
  const StageParams<T> sp = make_stage_params<T>(st);
  const int s = g.stride, t = l.taps;
  RowJob job{};
  job.taps = t;
  job.steps = l.steps;
  job.in_row_stride = in.row_stride;
  job.in_pixel_step = in.pixel_stride;
  job.out_pixel_step = int64_t(s) * out.pixel_stride;
  if constexpr (E == Epilogue::u8_residual) job.residual_pixel_step = int64_t(s) * st.residual->pixel_stride;
  for (int oy = row_begin; oy < row_end; ++oy) {
    const int ry = (oy + g.pad_top) % s, q = (oy + g.pad_top) / s;
    for (int rx = 0; rx < s; ++rx) {
      // Output columns ox ≡ rx − pad_left (mod s); the first one reads input column q0 − (taps − 1).
      const int ox0 = ((rx - g.pad_left) % s + s) % s;
      if (ox0 >= g.out_w) continue;
      job.count = (g.out_w - ox0 + s - 1) / s;
      const int q0 = (ox0 + g.pad_left) / s;
      job.in = in.pixel(q - (t - 1), q0 - (t - 1));
      const int sub = ry * s + rx;
      job.sub_weights = pk.weights + size_t(sub) * l.sub_bytes;
      job.sub_bias = pk.bias + size_t(sub) * l.engine.oc_padded;
      job.out = out.pixel(oy, ox0);
      if constexpr (E == Epilogue::u8_residual) job.residual = st.residual->pixel(oy, ox0);
      usmmla_row<T, E>(job, l, pk, sp, g.out_c);
    }
  }
}

template <class T>
void usmmla_conv(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
                 const ActivationView& out, int row_begin, int row_end) {
  if (st.residual) usmmla_conv_rows<T, Epilogue::u8_residual>(g, packed, in, st, out, row_begin, row_end);
  else usmmla_conv_rows<T, Epilogue::u8>(g, packed, in, st, out, row_begin, row_end);
}

template <class T>
void usmmla_conv_transpose(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
                           const ActivationView& out, int row_begin, int row_end) {
  if (st.residual) usmmla_conv_transpose_rows<T, Epilogue::u8_residual>(g, packed, in, st, out, row_begin, row_end);
  else usmmla_conv_transpose_rows<T, Epilogue::u8>(g, packed, in, st, out, row_begin, row_end);
}

}  // namespace
}  // namespace grconv::kernels::int8
