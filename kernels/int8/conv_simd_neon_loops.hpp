#pragma once
// The aarch64 side of the SIMD engine's tiles (conv_simd_impl.hpp), for the traits with quad steps (neon,
// neon_dotprod, neon_i8mm): the quad-step interface (has_quad_steps, quad_split, dot_lane_at, dot_step_at), the
// schedule attribute of the pipelined loops (GRCONV_SOURCE_ORDER_SCHEDULE), and the heads tile that takes its
// taps in pairs (conv_tile_tap_pairs). The pipelined quad loop itself is the has_quad_steps branch of conv_tile
// (conv_simd_tiles.hpp): moved into a function of its own, even an always-inlined one, GCC 12 compiles the
// aarch64 tiles to different code. The x86 traits have no quad steps and instantiate none of this; the usmmla
// tiles of neon_i8mm are conv_usmmla_neon.hpp.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "kernels/int8/conv_simd_output.hpp"
#include "kernels/int8/conv_simd_packing.hpp"
#include "kernels/int8/conv_simd_tile_args.hpp"

namespace grconv::kernels::int8 {
namespace {

// Traits with `load_quad(p)` (4 activation groups in the 4 lanes), `rebias_quad(x)` (what the dot product needs
// of them: u8 → s8 for sdot, nothing otherwise) and `dot_lane<L>(acc, x, w)` (dot with group L of x in every
// lane) take 4 steps per activation load in conv_tile.
template <class T>
inline constexpr bool has_quad_steps = requires(const uint8_t* p, typename T::V v) {
  T::load_quad(p);
  T::rebias_quad(v);
  T::template dot_lane<0>(v, v, v);
};

// Multiply-accumulate instructions per step in the quad loops: dot_lane<L> for L < 4 · quad_split<T> takes step
// L / quad_split of the quad. 1 for the dot products (one sdot per step); traits whose step needs several
// dependent instructions (int16 smlal: one per channel) split it, so that the loops interleave them across
// pixels instead of issuing a dependent pair back to back.
template <class T>
inline constexpr int quad_split = [] {
  if constexpr (requires { T::kQuadSplit; }) return T::kQuadSplit;
  else return 1;
}();

// dot_lane<l> for a lane index known once the loop over l is unrolled (the switch folds away).
template <class T>
inline typename T::V dot_lane_at(int l, typename T::V acc, typename T::V x, typename T::V w) {
  if constexpr (quad_split<T> == 2) {
    switch (l) {
      case 0: return T::template dot_lane<0>(acc, x, w);
      case 1: return T::template dot_lane<1>(acc, x, w);
      case 2: return T::template dot_lane<2>(acc, x, w);
      case 3: return T::template dot_lane<3>(acc, x, w);
      case 4: return T::template dot_lane<4>(acc, x, w);
      case 5: return T::template dot_lane<5>(acc, x, w);
      case 6: return T::template dot_lane<6>(acc, x, w);
      default: return T::template dot_lane<7>(acc, x, w);
    }
  } else {
    switch (l) {
      case 0: return T::template dot_lane<0>(acc, x, w);
      case 1: return T::template dot_lane<1>(acc, x, w);
      case 2: return T::template dot_lane<2>(acc, x, w);
      default: return T::template dot_lane<3>(acc, x, w);
    }
  }
}

// Step l of a quad, all quad_split<T> instructions of it.
template <class T>
inline typename T::V dot_step_at(int l, typename T::V acc, typename T::V x, typename T::V w) {
#pragma GCC unroll 2
  for (int h = 0; h < quad_split<T>; ++h) acc = dot_lane_at<T>(l * quad_split<T> + h, acc, x, w);
  return acc;
}

// Pixels between a quad's load and its re-bias in the pipelined loops: 3 pixels' dot products cover the load
// latency of an in-order core.
inline constexpr int kQuadRebiasLag = 3;

// Loops scheduled by their source order: the quad loop of conv_tile (see there) and the usmmla tile. On
// aarch64 GCC 12's pre-allocation scheduler hoists the next quad's loads above the dot products that still
// read those registers (the values then live twice: spills), and its load-pair fusion gathers the weight loads
// into ldp at the end of the loop, where an in-order core issues them back to back; both are off for the
// functions that carry this attribute only.
#if defined(__aarch64__) && defined(__GNUC__) && !defined(__clang__)
#define GRCONV_SOURCE_ORDER_SCHEDULE __attribute__((optimize("no-schedule-insns", "no-schedule-fusion")))
#else
#define GRCONV_SOURCE_ORDER_SCHEDULE
#endif

// One channel block, stride 1, an even number of taps per kernel row, channel_stride a multiple of 16, on traits
// with quad steps (aarch64: the heads, 4 outputs). With one block a 16-byte activation load would feed only 4
// dot products (and, for sdot, one re-bias eor each); here the taps are taken in pairs (2t, 2t + 1): input
// pixel i at quad q of tap 2t is also output i − 1's quad of tap 2t + 1, so each load feeds 8 dot products of two
// outputs, P + 1 loads per P outputs. m = channel_stride / 16 quads per pixel; quad q of a kernel row is
// channels 16·(q mod m).. of tap q / m, 16 bytes at 16·q from the row's first byte.
template <class T, int P, Epilogue E>
void conv_tile_tap_pairs(const TileArgs& a, const PackedView<T>& pk, const StageParams<T>& sp) {
  using V = typename T::V;
  V acc[1][P];
  const V bias = T::load(a.bias);
#pragma GCC unroll 32
  for (int p = 0; p < P; ++p) acc[0][p] = bias;
  const size_t step_bytes = size_t(T::kLanes) * T::kStepChannels * T::kElemBytes;
  const int m = int(a.in_pixel_step / 16);
  const int quads = a.steps / 4;
  for (int ky = 0; ky < a.taps; ++ky) {
    const uint8_t* row = a.in + ky * a.in_row_stride;
    const uint8_t* wrow = a.weights + size_t(ky) * a.steps * step_bytes;
    for (int q0 = 0; q0 < quads; q0 += 2 * m)
      for (int q = q0; q < q0 + m; ++q) {
        V w0[4], w1[4];
#pragma GCC unroll 4
        for (int l = 0; l < 4; ++l) {
          w0[l] = T::load_w(wrow + size_t(4 * q + l) * step_bytes);
          w1[l] = T::load_w(wrow + size_t(4 * (q + m) + l) * step_bytes);
        }
        const uint8_t* x = row + 16 * q;
#pragma GCC unroll 32
        for (int i = 0; i <= P; ++i) {
          const V xq = T::rebias_quad(T::load_quad(x + i * a.in_pixel_step));
          if (i < P) {
            acc[0][i] = dot_step_at<T>(0, acc[0][i], xq, w0[0]);
            acc[0][i] = dot_step_at<T>(1, acc[0][i], xq, w0[1]);
            acc[0][i] = dot_step_at<T>(2, acc[0][i], xq, w0[2]);
            acc[0][i] = dot_step_at<T>(3, acc[0][i], xq, w0[3]);
          }
          if (i > 0) {
            acc[0][i - 1] = dot_step_at<T>(0, acc[0][i - 1], xq, w1[0]);
            acc[0][i - 1] = dot_step_at<T>(1, acc[0][i - 1], xq, w1[1]);
            acc[0][i - 1] = dot_step_at<T>(2, acc[0][i - 1], xq, w1[2]);
            acc[0][i - 1] = dot_step_at<T>(3, acc[0][i - 1], xq, w1[3]);
          }
        }
      }
  }
  store_tile<T, 1, P, E>(acc, a, pk, sp);
}

}  // namespace
}  // namespace grconv::kernels::int8
