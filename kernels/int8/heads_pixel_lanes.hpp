#pragma once
// The heads (≤ 4 outputs, stride 1: in GR-ConvNet heads ∘ conv6, 10×10 over C = 16 or 32) with PIXELS in the
// vector lanes. With output channels in the lanes only 4 of 16 (zmm) or 8 (ymm) lanes would work; here lane
// q of accumulator (o, s) is output o of pixel x0 + P·s + q (P = pixels per vector), and every vpdpbusd
// multiplies P pixels × 4 input channels by one broadcast weight dword w[o][ky][kx][4 channels] (AVX2:
// vpmaddwd + vpaddd, P pixels × 2 channels widened to int16, exact: no saturating vpmaddubsw).
//
// RING OF REPACKED ROWS (scratch, sized from the geometry once, so a call allocates nothing): each input row
// a call reads is repacked once into "channel-group planes" — for each group of 4 input channels (AVX2: 2,
// as int16) a plane [column][4 bytes] — so one vector load gives P consecutive pixels × one group. The ring
// holds k rows (row iy in slot iy mod k): output row oy reads rows oy − pad_top + [0, k), one new row per
// output row.
// A row covers the columns the call reads (out_w + k − 1 from −pad_left, halo included, so the padding holds
// the zero point) plus zeros up to whole vectors: lanes past out_w compute garbage that is never stored.
//
// ZERO POINT: because the planes hold the zero point wherever the reference skips a tap (halo, padded
// channels: their weights are 0), Σ (x − z)·w = Σ x·w − z·Σ w exactly; pack folds −z·Σ w into the bias
// (int32 wrap-around arithmetic, like vpdpbusd itself: the true sum fits in int32, int8_ops.hpp).
//
// Traits T supply the vectors (ISA-specific; included only from ISA-flagged files):
//   V, kPixels, kMaxStrips (strips of kPixels held in registers: 4 · kMaxStrips accumulators),
//   kGroupChannels (4: u8 × s8 dwords; 2: int16 pairs),
//   set1(int32), load(const uint8_t*) (unaligned), dot(acc, x, w) (vpdpbusd), store_f32(dst, acc, scale, n)
//   (n ≤ kPixels floats: float(acc) · scale), repack_row(src, n_src, pixel_stride, dst, plane_bytes, groups,
//   chunks) (chunks · kPixels columns of every group plane, zero past n_src pixels).
// Geometries outside the scope (stride ≠ 1, more than 4 outputs) use the generic engine `Fallback`
// (conv_simd_impl.hpp) for pack, scratch and run alike.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

#include "kernels/int8/conv_simd_impl.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

constexpr int kPixelLaneHeads = 4;  // outputs computed per pixel (fewer heads: zero weights, not stored)

inline bool pixel_lane_heads_apply(const ConvGeometry& g) { return g.stride == 1 && g.out_c <= kPixelLaneHeads; }

template <class T>
struct PixelLaneLayout {
  int k, groups, strips, columns;  // columns: per plane row, a multiple of 16 (≥ strips · kPixels + k − 1)
  size_t plane_bytes, slot_bytes, weight_bytes;
  explicit PixelLaneLayout(const ConvGeometry& g)
      : k(g.kernel),
        groups(channel_stride(g.in_c) / T::kGroupChannels),
        strips((g.out_w + T::kPixels - 1) / T::kPixels),
        columns((strips * T::kPixels + k - 1 + 15) / 16 * 16),
        plane_bytes(size_t(columns) * 4),
        slot_bytes(size_t(groups) * plane_bytes),
        weight_bytes((size_t(k) * k * groups * kPixelLaneHeads * 4 + 63) / 64 * 64) {}
};

// Blob: weights int32 [ky][group][kx][o] (a dword: channels kGroupChannels·group + [0, kGroupChannels) as
// int8 or int16, 0 past in_c), then the folded bias int32 [4], then output_scale float [4].
template <class T, class Fallback>
size_t pixel_lane_heads_packed_size(const ConvGeometry& g) {
  if (!pixel_lane_heads_apply(g)) return simd_packed_size<Fallback>(g, false);
  return PixelLaneLayout<T>(g).weight_bytes + 2 * kPixelLaneHeads * 4;
}

template <class T, class Fallback>
void pixel_lane_heads_pack(const ConvGeometry& g, const ConvParams& p, void* packed) {
  if (!pixel_lane_heads_apply(g)) {
    simd_pack<Fallback>(g, p, false, packed);
    return;
  }
  const PixelLaneLayout<T> l(g);
  auto* base = static_cast<uint8_t*>(packed);
  std::memset(base, 0, pixel_lane_heads_packed_size<T, Fallback>(g));
  const int k = l.k;
  uint32_t bias[kPixelLaneHeads] = {};
  float scale[kPixelLaneHeads] = {};
  for (int o = 0; o < g.out_c; ++o) {
    int64_t sum_w = 0;
    for (int ky = 0; ky < k; ++ky)
      for (int kx = 0; kx < k; ++kx)
        for (int i = 0; i < g.in_c; ++i) {
          const int8_t v = p.weights[((size_t(o) * k + ky) * k + kx) * g.in_c + i];
          constexpr int G = T::kGroupChannels;
          const size_t dword = ((size_t(ky) * l.groups + i / G) * k + kx) * kPixelLaneHeads + o;
          if constexpr (G == 4) {
            base[dword * 4 + i % 4] = uint8_t(v);
          } else {
            const int16_t wide = v;
            std::memcpy(base + dword * 4 + 2 * (i % 2), &wide, 2);
          }
          sum_w += v;
        }
    // Wrap-around int32 (see the top): the unsigned arithmetic is the two's-complement sum without UB.
    bias[o] = uint32_t(p.bias ? p.bias[o] : 0) - uint32_t(int64_t(p.input_zero_point) * sum_w);
    scale[o] = p.output_scale ? p.output_scale[o] : 0.0f;
  }
  std::memcpy(base + l.weight_bytes, bias, sizeof bias);
  std::memcpy(base + l.weight_bytes + sizeof bias, scale, sizeof scale);
}

template <class T, class Fallback>
size_t pixel_lane_heads_scratch_size(const ConvGeometry& g) {
  if (!pixel_lane_heads_apply(g)) return simd_scratch_size<Fallback>(g, false);
  const PixelLaneLayout<T> l(g);
  return size_t(l.k) * l.slot_bytes;
}

// S strips of one output row from column x0: 4 · S accumulators, each broadcast weight used S times.
// rows[ky] points at column 0 of the ring slot holding input row oy − pad_top + ky.
template <class T, int S>
void pixel_lane_heads_tile(const PixelLaneLayout<T>& l, const int32_t* weights, const int32_t* bias, const float* scale,
                           const uint8_t* const* rows, int x0, int out_w, int heads, float* const* dst) {
  using V = typename T::V;
  constexpr int P = T::kPixels;
  const int k = l.k;
  V acc[kPixelLaneHeads][S];
#pragma GCC unroll 4
  for (int o = 0; o < kPixelLaneHeads; ++o)
#pragma GCC unroll 8
    for (int s = 0; s < S; ++s) acc[o][s] = T::set1(bias[o]);
  for (int ky = 0; ky < k; ++ky) {
    const uint8_t* row = rows[ky] + size_t(x0) * 4;
    const int32_t* wk = weights + size_t(ky) * l.groups * k * kPixelLaneHeads;
    for (int grp = 0; grp < l.groups; ++grp) {
      const uint8_t* plane = row + size_t(grp) * l.plane_bytes;
      const int32_t* wg = wk + size_t(grp) * k * kPixelLaneHeads;
      for (int kx = 0; kx < k; ++kx) {
        const V w0 = T::set1(wg[4 * kx + 0]), w1 = T::set1(wg[4 * kx + 1]);
        const V w2 = T::set1(wg[4 * kx + 2]), w3 = T::set1(wg[4 * kx + 3]);
#pragma GCC unroll 8
        for (int s = 0; s < S; ++s) {
          const V x = T::load(plane + size_t(kx + s * P) * 4);
          acc[0][s] = T::dot(acc[0][s], x, w0);
          acc[1][s] = T::dot(acc[1][s], x, w1);
          acc[2][s] = T::dot(acc[2][s], x, w2);
          acc[3][s] = T::dot(acc[3][s], x, w3);
        }
      }
    }
  }
  for (int o = 0; o < heads; ++o)
#pragma GCC unroll 8
    for (int s = 0; s < S; ++s) {
      const int x = x0 + s * P, n = std::min(P, out_w - x);
      if (n > 0) T::store_f32(dst[o] + x, acc[o][s], scale[o], n);
    }
}

template <class T>
using PixelLaneTileFn = void (*)(const PixelLaneLayout<T>&, const int32_t*, const int32_t*, const float*,
                                 const uint8_t* const*, int, int, int, float* const*);

template <class T, int... Ss>
constexpr auto pixel_lane_tiles(std::integer_sequence<int, Ss...>) {
  struct Table {
    PixelLaneTileFn<T> fn[sizeof...(Ss) + 1];
  };
  return Table{{nullptr, &pixel_lane_heads_tile<T, Ss + 1>...}};
}

template <class T, class Fallback>
void pixel_lane_heads_run(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
                          int row_begin, int row_end, void* scratch) {
  if (!pixel_lane_heads_apply(g)) {
    simd_heads<Fallback>(g, packed, in, out, row_begin, row_end, scratch);
    return;
  }
  static constexpr auto kTiles = pixel_lane_tiles<T>(std::make_integer_sequence<int, T::kMaxStrips>{});
  const PixelLaneLayout<T> l(g);
  const auto* base = static_cast<const uint8_t*>(packed);
  const auto* weights = reinterpret_cast<const int32_t*>(base);
  int32_t bias[kPixelLaneHeads];
  float scale[kPixelLaneHeads];
  std::memcpy(bias, base + l.weight_bytes, sizeof bias);
  std::memcpy(scale, base + l.weight_bytes + sizeof bias, sizeof scale);
  auto* ring = static_cast<uint8_t*>(scratch);
  const int k = l.k;
  auto slot = [&](int iy) { return ring + size_t((iy % k + k) % k) * l.slot_bytes; };
  const int n_src = g.out_w + k - 1, chunks = l.columns / T::kPixels;
  auto repack = [&](int iy) {
    T::repack_row(in.pixel(iy, -g.pad_left), n_src, in.pixel_stride, slot(iy), l.plane_bytes, l.groups, chunks);
  };
  // Strips per row in near-equal tiles of at most kMaxStrips.
  const int tiles = (l.strips + T::kMaxStrips - 1) / T::kMaxStrips;
  const int per_tile = l.strips / tiles, longer = l.strips % tiles;
  for (int iy = row_begin - g.pad_top; iy < row_begin - g.pad_top + k - 1; ++iy) repack(iy);
  for (int oy = row_begin; oy < row_end; ++oy) {
    repack(oy - g.pad_top + k - 1);
    const uint8_t* rows[16];  // check_geometry: kernel ≤ 16
    for (int ky = 0; ky < k; ++ky) rows[ky] = slot(oy - g.pad_top + ky);
    float* dst[kPixelLaneHeads] = {};
    for (int o = 0; o < g.out_c; ++o) dst[o] = out.planes[o] + int64_t(oy) * out.row_stride;
    int x0 = 0;
    for (int t = 0; t < tiles; ++t) {
      const int s = per_tile + (t < longer ? 1 : 0);
      kTiles.fn[s](l, weights, bias, scale, rows, x0, g.out_w, g.out_c, dst);
      x0 += s * T::kPixels;
    }
  }
}

// The kernel-set entry (dispatch.hpp): these heads with their own packing, the engine's (Fallback) outside
// pixel_lane_heads_apply.
template <class T, class Fallback>
constexpr HeadsOp pixel_lane_heads_op(const char* name) {
  return {name, pixel_lane_heads_packed_size<T, Fallback>, pixel_lane_heads_pack<T, Fallback>,
          pixel_lane_heads_scratch_size<T, Fallback>, pixel_lane_heads_run<T, Fallback>};
}

}  // namespace
}  // namespace grconv::kernels::int8
