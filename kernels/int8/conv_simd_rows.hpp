#pragma once
// The row drivers of the SIMD engine (conv_simd_impl.hpp): one output row (or one sub-pixel phase of it) cut
// into tiles (run_row picks the tile kind and width), the input rows as the tiles read them (u8 in place, or
// widened to int16 in scratch), and the ops over a range of output rows: convolution, heads, and the sub-pixel
// transposed convolution.
#include <cstddef>
#include <cstdint>

#include "kernels/int8/conv_simd_neon_loops.hpp"
#include "kernels/int8/conv_simd_output.hpp"
#include "kernels/int8/conv_simd_packing.hpp"
#include "kernels/int8/conv_simd_tile_args.hpp"
#include "kernels/int8/conv_simd_tiles.hpp"
#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

// ---- One output row (or one sub-pixel phase of it) --------------------------------------------------------

struct RowJob {
  const uint8_t* in;  // input bytes (u8 or widened) of output pixel 0 at tap (0, 0)
  int64_t in_row_stride;
  int64_t in_pixel_step;
  bool unit_stride;  // consecutive outputs read consecutive input pixels
  int taps, steps;
  const uint8_t* sub_weights;  // this sub-kernel's weights (block 0)
  const int32_t* sub_bias;     // this sub-kernel's bias (channel 0)
  int count;                   // output pixels in this row / phase
  uint8_t* out;                // output pixel 0, channel 0
  int64_t out_pixel_step;
  const uint8_t* residual;
  int64_t residual_pixel_step;
  float* planes[kMaxHeads];
  int64_t plane_pixel_step;
};

// The tile arguments that follow from the row job alone (every row driver starts from these).
inline TileArgs row_tile_args(const RowJob& job, size_t block_bytes, int out_c) {
  TileArgs a{};
  a.in_row_stride = job.in_row_stride;
  a.in_pixel_step = job.in_pixel_step;
  a.taps = job.taps;
  a.steps = job.steps;
  a.block_bytes = block_bytes;
  a.out_c = out_c;
  a.out_pixel_step = job.out_pixel_step;
  a.residual_pixel_step = job.residual_pixel_step;
  a.plane_pixel_step = job.plane_pixel_step;
  return a;
}

// Width of the next tile when `left` pixels remain: even tiles, the remainder spread rather than left as one
// narrow tile.
inline int even_tile_width(int left, int max_p) {
  const int tiles = (left + max_p - 1) / max_p;
  return (left + tiles - 1) / tiles;
}

// Points a u8 tile (block at a.first_channel) at pixel x of the row: input, output and residual.
template <Epilogue E>
inline void place_u8_tile(TileArgs& a, const RowJob& job, int x) {
  a.in = job.in + x * job.in_pixel_step;
  a.out = job.out + x * job.out_pixel_step + a.first_channel;
  if constexpr (E == Epilogue::u8_residual) a.residual = job.residual + x * job.residual_pixel_step + a.first_channel;
}

template <class T, Epilogue E>
void run_row(const RowJob& job, const PackLayout<T>& l, const PackedView<T>& pk, const StageParams<T>& sp, int out_c) {
  TileArgs a = row_tile_args(job, l.block_bytes, out_c);
  float* planes[kMaxHeads];
  a.planes = planes;
  // A single channel block at stride 1 with a 2- or 9-tap kernel row takes the kernel-width blocked tile.
  const bool kw_path = T::kKernelWidthBlocking && l.blocks == 1 && E != Epilogue::u8_residual && job.unit_stride &&
                       (job.taps == 2 || job.taps == 9);
  // The heads on quad-step traits: taps in pairs when the geometry allows (conv_tile_tap_pairs).
  bool pair_path = false;
  if constexpr (has_quad_steps<T> && E == Epilogue::f32_heads)
    pair_path = l.blocks == 1 && job.unit_stride && job.taps % 2 == 0 && job.in_pixel_step % 16 == 0 &&
                int64_t(l.steps) * 4 == job.taps * job.in_pixel_step;
  for (int b = 0; b < l.blocks;) {
    const int ocb = (l.blocks - b >= 2 && E != Epilogue::f32_heads) ? 2 : 1;
    int max_p = ocb == 2 ? T::kMaxP2 : T::kMaxP1;
    if constexpr (T::kKernelWidthBlocking)
      if (kw_path) max_p = job.taps == 2 ? KwTileTable<T, 2, E>::kMaxP : KwTileTable<T, 9, E>::kMaxP;
    if constexpr (has_quad_steps<T> && E == Epilogue::f32_heads)
      if (pair_path) max_p = TapPairTileTable<T, E>::kMaxP;
    a.weights = job.sub_weights + size_t(b) * l.block_bytes;
    a.bias = job.sub_bias + b * T::kLanes;
    a.first_channel = b * T::kLanes;
    for (int x = 0; x < job.count;) {
      const int p = even_tile_width(job.count - x, max_p);
      if constexpr (E == Epilogue::f32_heads) {
        a.in = job.in + x * job.in_pixel_step;
        for (int o = 0; o < out_c; ++o) planes[o] = job.planes[o] + x * job.plane_pixel_step;
      } else {
        place_u8_tile<E>(a, job, x);
      }
      if constexpr (E != Epilogue::u8_residual && T::kKernelWidthBlocking) {
        if (kw_path) {
          // The network's C = 16 conv1 (9 taps of 4 channels) and conv5 (2 taps of 32) with a fixed pixel step.
          constexpr bool kFixedSteps = E == Epilogue::u8;
          if (kFixedSteps && job.taps == 2 && job.in_pixel_step == 32)
            KwTileTable<T, 2, E, kFixedSteps ? 32 : 0>::table.fn[p](a, pk, sp);
          else if (kFixedSteps && job.taps == 9 && job.in_pixel_step == 4)
            KwTileTable<T, 9, E, kFixedSteps ? 4 : 0>::table.fn[p](a, pk, sp);
          else if (job.taps == 2) KwTileTable<T, 2, E>::table.fn[p](a, pk, sp);
          else KwTileTable<T, 9, E>::table.fn[p](a, pk, sp);
          x += p;
          continue;
        }
      }
      if constexpr (has_quad_steps<T> && E == Epilogue::f32_heads) {
        if (pair_path) {
          TapPairTileTable<T, E>::table.fn[p](a, pk, sp);
          x += p;
          continue;
        }
      }
      if (ocb == 2) TileTable<T, 2, (E == Epilogue::f32_heads ? Epilogue::u8 : E)>::table.fn[p](a, pk, sp);
      else TileTable<T, 1, E>::table.fn[p](a, pk, sp);
      x += p;
    }
    b += ocb;
  }
}

// ---- Input rows: u8 in place, or widened to int16 in scratch (AVX2) -----------------------------------------

// Geometry of the input columns a call may read: [-margin, in_w + margin).
inline int read_margin(const ConvGeometry& g, bool transposed) { return input_halo(g, transposed); }

template <class T>
size_t simd_scratch_size(const ConvGeometry& g, bool transposed) {
  if constexpr (T::kElemBytes == 1) {
    return 0;
  } else {
    const PackLayout<T> l(g, transposed);
    const int margin = read_margin(g, transposed);
    // taps widened rows, plus one spare step of slack for the last broadcast.
    return align64(size_t(l.taps) * (size_t(g.in_w) + 2 * margin) * l.cs * 2 + 64);
  }
}

// Pointer to input row iy (column -margin) in the layout the tiles read; widens when the traits want int16.
template <class T>
struct RowSource {
  const ActivationView& in;
  int margin;
  int cs;
  uint8_t* scratch;
  int64_t widened_row_bytes;

  RowSource(const ActivationView& v, const ConvGeometry& g, bool transposed, void* s)
      : in(v),
        margin(read_margin(g, transposed)),
        cs(channel_stride(g.in_c)),
        scratch(static_cast<uint8_t*>(s)),
        widened_row_bytes(int64_t(g.in_w + 2 * margin) * channel_stride(g.in_c) * 2) {}

  // Makes `rows` consecutive input rows starting at iy readable; returns (pointer to column 0 of the first
  // row, row stride, pixel stride) in the tile's element layout.
  void prepare(int iy, int rows, const uint8_t*& col0, int64_t& row_stride, int64_t& pixel_bytes) const {
    if constexpr (T::kElemBytes == 1) {
      col0 = in.pixel(iy, 0);
      row_stride = in.row_stride;
      pixel_bytes = in.pixel_stride;
    } else {
      const int64_t bytes = int64_t(in.w + 2 * margin) * cs;
      for (int r = 0; r < rows; ++r)
        T::widen_row(reinterpret_cast<int16_t*>(scratch + r * widened_row_bytes), in.pixel(iy + r, -margin), bytes);
      col0 = scratch + int64_t(margin) * cs * 2;
      row_stride = widened_row_bytes;
      pixel_bytes = int64_t(cs) * 2;
    }
  }
};

// ---- The ops ------------------------------------------------------------------------------------------------

template <class T, Epilogue E>
void conv_rows(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
               const ActivationView* out, const FloatPlanes* planes, int row_begin, int row_end, void* scratch) {
  const PackLayout<T> l(g, false);
  const PackedView<T> pk(l, packed);
  const StageParams<T> sp = make_stage_params<T>(st);
  const RowSource<T> src(in, g, false, scratch);
  RowJob job{};
  job.taps = l.taps;
  job.steps = l.steps;
  job.sub_weights = pk.weights;
  job.sub_bias = pk.bias;
  job.count = g.out_w;
  for (int oy = row_begin; oy < row_end; ++oy) {
    const uint8_t* col0;
    int64_t row_stride, pixel_bytes;
    src.prepare(oy * g.stride - g.pad_top, g.kernel, col0, row_stride, pixel_bytes);
    job.in = col0 - g.pad_left * pixel_bytes;
    job.in_row_stride = row_stride;
    job.in_pixel_step = g.stride * pixel_bytes;
    job.unit_stride = g.stride == 1;
    if constexpr (E == Epilogue::f32_heads) {
      for (int o = 0; o < g.out_c; ++o) job.planes[o] = planes->planes[o] + int64_t(oy) * planes->row_stride;
      job.plane_pixel_step = 1;
    } else {
      job.out = out->pixel(oy, 0);
      job.out_pixel_step = out->pixel_stride;
      if constexpr (E == Epilogue::u8_residual) {
        job.residual = st.residual->pixel(oy, 0);
        job.residual_pixel_step = st.residual->pixel_stride;
      }
    }
    run_row<T, E>(job, l, pk, sp, g.out_c);
  }
}

template <class T>
void simd_conv(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
               const ActivationView& out, int row_begin, int row_end, void* scratch) {
  if (st.residual) conv_rows<T, Epilogue::u8_residual>(g, packed, in, st, &out, nullptr, row_begin, row_end, scratch);
  else conv_rows<T, Epilogue::u8>(g, packed, in, st, &out, nullptr, row_begin, row_end, scratch);
}

template <class T>
void simd_heads(const ConvGeometry& g, const void* packed, const ActivationView& in, const FloatPlanes& out,
                int row_begin, int row_end, void* scratch) {
  conv_rows<T, Epilogue::f32_heads>(g, packed, in, OutputStage{}, nullptr, &out, row_begin, row_end, scratch);
}

template <class T, Epilogue E>
void conv_transpose_rows(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
                         const ActivationView& out, int row_begin, int row_end, void* scratch) {
  const PackLayout<T> l(g, true);
  const PackedView<T> pk(l, packed);
  const StageParams<T> sp = make_stage_params<T>(st);
  const RowSource<T> src(in, g, true, scratch);
  const int s = g.stride, t = l.taps;
  RowJob job{};
  job.taps = t;
  job.steps = l.steps;
  job.out_pixel_step = int64_t(s) * out.pixel_stride;
  if constexpr (E == Epilogue::u8_residual) job.residual_pixel_step = int64_t(s) * st.residual->pixel_stride;
  for (int oy = row_begin; oy < row_end; ++oy) {
    const int ry = (oy + g.pad_top) % s, q = (oy + g.pad_top) / s;
    const uint8_t* col0;
    int64_t row_stride, pixel_bytes;
    src.prepare(q - (t - 1), t, col0, row_stride, pixel_bytes);
    job.in_row_stride = row_stride;
    job.in_pixel_step = pixel_bytes;
    job.unit_stride = true;
    for (int rx = 0; rx < s; ++rx) {
      // Output columns ox ≡ rx − pad_left (mod s); the first one reads input column q0 − (taps − 1).
      const int ox0 = ((rx - g.pad_left) % s + s) % s;
      if (ox0 >= g.out_w) continue;
      job.count = (g.out_w - ox0 + s - 1) / s;
      const int q0 = (ox0 + g.pad_left) / s;
      job.in = col0 + int64_t(q0 - (t - 1)) * pixel_bytes;
      const int sub = ry * s + rx;
      job.sub_weights = pk.weights + size_t(sub) * l.sub_bytes;
      job.sub_bias = pk.bias + size_t(sub) * l.oc_padded;
      job.out = out.pixel(oy, ox0);
      if constexpr (E == Epilogue::u8_residual) job.residual = st.residual->pixel(oy, ox0);
      run_row<T, E>(job, l, pk, sp, g.out_c);
    }
  }
}

template <class T>
void simd_conv_transpose(const ConvGeometry& g, const void* packed, const ActivationView& in, const OutputStage& st,
                         const ActivationView& out, int row_begin, int row_end, void* scratch) {
  if (st.residual) conv_transpose_rows<T, Epilogue::u8_residual>(g, packed, in, st, out, row_begin, row_end, scratch);
  else conv_transpose_rows<T, Epilogue::u8>(g, packed, in, st, out, row_begin, row_end, scratch);
}

}  // namespace
}  // namespace grconv::kernels::int8
