#pragma once
// The channel-lane tiles of the SIMD engine (conv_simd_impl.hpp) and the tables the row drivers pick tiles from.
// conv_tile: OCB channel blocks × P pixels; on x86 one broadcast activation group per pixel and step, on the
// quad-step traits (aarch64, conv_simd_neon_loops.hpp) the pipelined quad loop first and the one-step loop for
// the steps left over. conv_tile_kw: one channel block with the taps of a kernel row held in registers (traits
// with kKernelWidthBlocking: AVX-512). The tables index each tile kind by pixel count within its register budget.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "kernels/int8/conv_simd_neon_loops.hpp"
#include "kernels/int8/conv_simd_output.hpp"
#include "kernels/int8/conv_simd_packing.hpp"
#include "kernels/int8/conv_simd_tile_args.hpp"

namespace grconv::kernels::int8 {
namespace {

template <class T, int OCB, int P, Epilogue E>
GRCONV_SOURCE_ORDER_SCHEDULE void conv_tile(const TileArgs& a, const PackedView<T>& pk, const StageParams<T>& sp) {
  using V = typename T::V;
  V acc[OCB][P];
#pragma GCC unroll 4
  for (int b = 0; b < OCB; ++b) {
    const V bias = T::load(a.bias + b * T::kLanes);
#pragma GCC unroll 32
    for (int p = 0; p < P; ++p) acc[b][p] = bias;
  }
  const size_t step_bytes = size_t(T::kLanes) * T::kStepChannels * T::kElemBytes;
  for (int ky = 0; ky < a.taps; ++ky) {
    const uint8_t* row = a.in + ky * a.in_row_stride;
    const uint8_t* wrow = a.weights + size_t(ky) * a.steps * step_bytes;
    int j = 0;
    if constexpr (has_quad_steps<T>) {
      // Four steps at a time: one 16-byte load gives a pixel's next 4 activation groups, and each dot product
      // picks its group by lane (aarch64 indexed sdot/sudot/smlal), so no broadcast competes with the dot
      // products for the vector pipes. The 4 steps of one pixel are 16 contiguous bytes of the kernel row.
      // Software-pipelined for in-order cores (Cortex-A55 issues in program order and waits for a load, a
      // re-bias or a dot product whose input is not ready; GRCONV_SOURCE_ORDER_SCHEDULE keeps this order as
      // the schedule): the dot products go lane by lane over all blocks and pixels, so the ones into one
      // accumulator are OCB · P apart; each weight register is reloaded with the next quad's weights right
      // after its lane, each pixel's activations after its last dot product, and re-biased kQuadRebiasLag
      // pixels later, when the load has landed. The last quad's reloads are not used; they read 16 bytes past
      // each pixel's kernel row (the row's halo, kActivationGuardBytes, or the widened rows' slack) and 4
      // steps of weights past the row (inside the packed blob: the next row or block, or the parameter section
      // that follows the weights).
      const int quads = a.steps / 4;
      if (quads > 0) {
        V w[OCB][4], xq[P];
#pragma GCC unroll 4
        for (int b = 0; b < OCB; ++b)
#pragma GCC unroll 4
          for (int l = 0; l < 4; ++l) w[b][l] = T::load_w(wrow + b * a.block_bytes + l * step_bytes);
#pragma GCC unroll 32
        for (int p = 0; p < P; ++p) xq[p] = T::rebias_quad(T::load_quad(row + p * a.in_pixel_step));
        for (int q = 0; q < quads; ++q) {
          const uint8_t* wp = wrow + size_t(4 * (q + 1)) * step_bytes;
          const uint8_t* xp = row + 16 * (q + 1);
          constexpr int S = quad_split<T>;
#pragma GCC unroll 8
          for (int l = 0; l < 4 * S; ++l) {
#pragma GCC unroll 32
            for (int p = 0; p < P; ++p) {
#pragma GCC unroll 4
              for (int b = 0; b < OCB; ++b) acc[b][p] = dot_lane_at<T>(l, acc[b][p], xq[p], w[b][l / S]);
              if (l == 4 * S - 1) {
                xq[p] = T::load_quad(xp + p * a.in_pixel_step);
                if (p >= kQuadRebiasLag) xq[p - kQuadRebiasLag] = T::rebias_quad(xq[p - kQuadRebiasLag]);
              }
            }
            if (l % S == S - 1) {  // the last use of step l / S's weights
#pragma GCC unroll 4
              for (int b = 0; b < OCB; ++b) w[b][l / S] = T::load_w(wp + b * a.block_bytes + (l / S) * step_bytes);
            }
          }
#pragma GCC unroll 4
          for (int p = std::max(0, P - kQuadRebiasLag); p < P; ++p) xq[p] = T::rebias_quad(xq[p]);
        }
        j = 4 * quads;
      }
    }
    for (; j < a.steps; ++j) {
      V w[OCB];
#pragma GCC unroll 4
      for (int b = 0; b < OCB; ++b) w[b] = T::load_w(wrow + b * a.block_bytes + j * step_bytes);
      const uint8_t* x = row + 4 * j;
#pragma GCC unroll 32
      for (int p = 0; p < P; ++p) {
        const V xb = T::bcast(x + p * a.in_pixel_step);
#pragma GCC unroll 4
        for (int b = 0; b < OCB; ++b) acc[b][p] = T::dot(acc[b][p], xb, w[b]);
      }
    }
  }
  store_tile<T, OCB, P, E>(acc, a, pk, sp);
}

// One channel block, stride 1, the KW taps of a kernel row held in registers: each broadcast input pixel
// feeds every output of the tile it touches (up to KW dot products instead of one). This is what makes layers
// with a single block of output channels (C = 16: conv1, conv5, conv6; the heads) compute-bound rather than
// bound by one broadcast load per dot product.
//
// kPixelBytes > 0 fixes the input pixel step at compile time (the network's C = 16 conv1 and conv5): the up to
// P + KW − 1 broadcast addresses of a step are then displacements of one register. With the step a run-time
// value GCC kept up to 29 products xi · step live, spilled them, and rebuilt them for every kernel row
// (~170 scalar instructions per row of 189 dot products on conv1).
template <class T, int KW, int P, Epilogue E, int kPixelBytes = 0>
void conv_tile_kw(const TileArgs& a, const PackedView<T>& pk, const StageParams<T>& sp) {
  using V = typename T::V;
  V acc[1][P];
  const V bias = T::load(a.bias);
#pragma GCC unroll 32
  for (int p = 0; p < P; ++p) acc[0][p] = bias;
  const size_t step_bytes = size_t(T::kLanes) * T::kStepChannels * T::kElemBytes;
  const int64_t pixel_step = kPixelBytes > 0 ? kPixelBytes : a.in_pixel_step;
  // dot steps per input pixel (channel_stride / kStepChannels)
  const int per_pixel = kPixelBytes > 0 ? kPixelBytes / (T::kStepChannels * T::kElemBytes) : a.steps / KW;
  for (int ky = 0; ky < a.taps; ++ky) {
    const uint8_t* row = a.in + ky * a.in_row_stride;
    const uint8_t* wrow = a.weights + size_t(ky) * a.steps * step_bytes;
    for (int j = 0; j < per_pixel; ++j) {
      V w[KW];
#pragma GCC unroll 16
      for (int kx = 0; kx < KW; ++kx) w[kx] = T::load_w(wrow + size_t(kx * per_pixel + j) * step_bytes);
      const uint8_t* x = row + 4 * j;
#pragma GCC unroll 64
      for (int xi = 0; xi < P + KW - 1; ++xi) {
        const V xb = T::bcast(x + xi * pixel_step);
#pragma GCC unroll 16
        for (int kx = 0; kx < KW; ++kx) {
          const int p = xi - kx;
          if (p >= 0 && p < P) acc[0][p] = T::dot(acc[0][p], xb, w[kx]);
        }
      }
    }
  }
  store_tile<T, 1, P, E>(acc, a, pk, sp);
}

// Tile functions indexed by pixel count: fn[P] for P in [1, kMaxP] (fn[0] unused). `tile_for` is a lambda
// template giving the tile function of a pixel count, `[]<int P>() { return &some_tile<..., P, ...>; }`.
template <class T>
using TileFn = void (*)(const TileArgs&, const PackedView<T>&, const StageParams<T>&);

template <class T, int kMaxP, class TileFor>
constexpr auto make_pixel_table(TileFor tile_for) {
  struct Table {
    TileFn<T> fn[kMaxP + 1];
  };
  return [&]<int... Ps>(std::integer_sequence<int, Ps...>) {
    return Table{{nullptr, tile_for.template operator()<Ps + 1>()...}};
  }
  (std::make_integer_sequence<int, kMaxP>{});
}

// One (OCB, epilogue) of the channel-block tiles.
template <class T, int OCB, Epilogue E>
struct TileTable {
  static constexpr int kMaxP = OCB == 1 ? T::kMaxP1 : T::kMaxP2;
  static constexpr auto table = make_pixel_table<T, kMaxP>([]<int P>() { return &conv_tile<T, OCB, P, E>; });
};

// 10 accumulators + 8 weights + the 11 activation loads GCC hoists + the re-bias constant fit 32 registers.
template <class T, Epilogue E>
struct TapPairTileTable {
  static constexpr int kMaxP = 10;
  static constexpr auto table = make_pixel_table<T, kMaxP>([]<int P>() { return &conv_tile_tap_pairs<T, P, E>; });
};

// Register budget: KW weights + P accumulators + a broadcast within T::kRegisters.
template <class T, int KW, Epilogue E, int kPixelBytes = 0>
struct KwTileTable {
  static constexpr int kMaxP = std::min(24, T::kRegisters - KW - 2);
  static constexpr auto table = make_pixel_table<T, kMaxP>(
      []<int P>() { return &conv_tile_kw<T, KW, P, E, kPixelBytes>; });
};

}  // namespace
}  // namespace grconv::kernels::int8
