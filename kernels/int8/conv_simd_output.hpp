#pragma once
// The output stage of the SIMD engine (conv_simd_impl.hpp): the vector fixed point (requantize, lane by lane
// equal to fixed_point.hpp), the per-call constants (StageParams), and store_tile, which turns a tile's int32
// accumulators into output bytes (requantize, optional residual, zero point, clamp) or, for the heads, floats;
// unrolled in the tile, or out of line (store_block, store_block_relu) on traits that ask for it.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "kernels/int8/conv_simd_packing.hpp"
#include "kernels/int8/conv_simd_tile_args.hpp"
#include "kernels/int8/fixed_point.hpp"
#include "kernels/int8/int8_ops.hpp"

namespace grconv::kernels::int8 {
namespace {

// ---- Vector fixed point (lane by lane equal to fixed_point.hpp) -------------------------------------------

// multiply_by_quantized_multiplier. The saturating left shift only runs when some channel has one, and the
// INT32_MIN × INT32_MIN saturation of the high multiply only when a multiplier can be INT32_MIN (never for
// the quantizer's multipliers in [2^30, 2^31 − 1]); both flags are per layer, so the branches are predictable.
template <class T, bool kLeft>
inline typename T::V requantize(typename T::V acc, typename T::V mult, typename T::V left, typename T::V right,
                                typename T::V mask, typename T::V threshold, bool saturate = true) {
  if constexpr (kLeft) acc = T::sat_left_shift(acc, left);
  return T::rdbp(saturate ? T::srdhm(acc, mult) : T::srdhm_unsaturated(acc, mult), right, mask, threshold);
}

// Per-channel output-stage constants of one block.
template <class T>
struct BlockParams {
  typename T::V mult, left, right, mask, threshold;
};

// Output-stage constants shared by the whole call.
template <class T>
struct StageParams {
  typename T::V zero_point, clamp_min, clamp_max;
  int32_t zero_point_value = 0;
  bool relu = false;  // clamp_min ≥ zero_point: negative outputs clamp to the zero point or above
  // residual
  typename T::V r_zero_point, r_mult, r_left, r_right, r_mask, r_threshold, fine_mask, fine_threshold, fine_shift;
  bool r_left_shift = false;
  // The usual residual multiplier (s_res / s_out · 2^8: a left shift, no right shift, not INT32_MIN): with
  // |r − zero_point| ≤ 255 the shift cannot saturate below 2^23, so the term is one shift and one high multiply.
  bool r_fast = false;
  int r_left_count = 0;
};

template <class T>
StageParams<T> make_stage_params(const OutputStage& st) {
  StageParams<T> s;
  s.zero_point = T::set1(st.zero_point);
  s.clamp_min = T::set1(st.clamp_min);
  s.clamp_max = T::set1(st.clamp_max);
  s.zero_point_value = st.zero_point;
  s.relu = st.clamp_min >= st.zero_point;
  const int32_t rs = st.residual_shift;
  const int32_t rl = rs > 0 ? rs : 0, rr = rs > 0 ? 0 : -rs;
  s.r_zero_point = T::set1(st.residual ? st.residual->zero_point : 0);
  s.r_mult = T::set1(st.residual_multiplier);
  s.r_left = T::set1(rl);
  s.r_right = T::set1(rr);
  s.r_mask = T::set1(int32_t((int64_t(1) << rr) - 1));
  s.r_threshold = T::set1(int32_t((int64_t(1) << rr) - 1) >> 1);
  s.r_left_shift = rl > 0;
  s.r_fast = rr == 0 && rl <= 22 && st.residual_multiplier != std::numeric_limits<int32_t>::min();
  s.r_left_count = rl;
  const int32_t fine_mask = (1 << kResidualFineBits) - 1;
  s.fine_mask = T::set1(fine_mask);
  s.fine_threshold = T::set1(fine_mask >> 1);
  s.fine_shift = T::set1(kResidualFineBits);
  return s;
}

// Output stage of `count` pixels of one channel block (first channel c0, n ≤ kLanes of them valid), from
// accumulators in memory. Out of line and looped: a tile hands its accumulators over through the stack (one
// vector store and load each), so the per-channel and per-call constants stay in registers, the tiles stay
// small, and the left-shift / INT32_MIN-multiplier / residual-term cases are chosen once per call instead of per
// pixel. Unrolled in the tile, the same stage had 23 live accumulators beside its constants: GCC rebuilt the
// constants and re-tested the flags for every pixel (~100 instructions per vector, ~200 with the residual).
template <class T, Epilogue E, bool kLeft, bool kSat, bool kResidualFast>
[[gnu::noinline]] void store_block(const typename T::V* acc, int count, int c0, int n, uint8_t* out,
                                   int64_t out_pixel_step, const uint8_t* residual, int64_t residual_pixel_step,
                                   const PackedView<T>& pk, const StageParams<T>& sp) {
  using V = typename T::V;
  const V mult = T::load(pk.multiplier + c0), left = T::load(pk.left + c0), right = T::load(pk.right + c0);
  const V mask = T::load(pk.round_mask + c0), threshold = T::load(pk.round_threshold + c0);
  // Locals, not sp's members: a byte store may alias sp, which would reload them after every pixel.
  const StageParams<T> c = sp;
  for (int p = 0; p < count; ++p) {
    V v = requantize<T, kLeft>(acc[p], mult, left, right, mask, threshold, kSat);
    if constexpr (E == Epilogue::u8_residual) {
      const V r = T::sub(T::load_u8(residual + p * residual_pixel_step, n), c.r_zero_point);
      const V rq = kResidualFast ? T::srdhm_unsaturated(T::shift_left(r, c.r_left_count), c.r_mult)
                                 : requantize<T, true>(r, c.r_mult, c.r_left, c.r_right, c.r_mask, c.r_threshold);
      v = T::rdbp(T::add(v, rq), c.fine_shift, c.fine_mask, c.fine_threshold);
    }
    v = T::min(T::max(T::add(v, c.zero_point), c.clamp_min), c.clamp_max);
    T::store_u8(out + p * out_pixel_step, v, n);
  }
}

// Traits with a fused 64-bit ReLU requantization (AVX-512): `FusedRelu fused_relu(multiplier, right, zero_point)`
// (the per-channel constants of one block) and `requantize_relu(acc, constants)`.
template <class T>
inline constexpr bool has_fused_relu = requires(typename T::V v, const int32_t* p) {
  T::requantize_relu(v, T::fused_relu(p, p, 0));
};

// The output stage of a ReLU layer (clamp_min ≥ zero point) whose channels all shift right by 1..kFusedMaxRight,
// with no INT32_MIN multiplier: the two roundings and the zero point as ONE rounding shift of the 64-bit product,
//   v = (acc · m + 2^30 + (1 + 2 · zero_point) · 2^(30 + e)) >> (31 + e)
// = floor((srdhm(acc, m) + 2^(e − 1)) / 2^e) + zero_point (nested floors of integer divisions merge): the
// rounding divide rounded half UP. rounding_divide_by_pot rounds half away from zero, which differs only for a
// negative srdhm, and there both are ≤ 0, so v ≤ zero_point ≤ clamp_min: the same byte after the clamp.
// About half the operations of the two-step stage (no sign correction, no 32-bit rounding and shifts).
template <class T>
[[gnu::noinline]] void store_block_relu(const typename T::V* acc, int count, int c0, int n, uint8_t* out,
                                        int64_t out_pixel_step, const uint8_t*, int64_t, const PackedView<T>& pk,
                                        const StageParams<T>& sp) {
  using V = typename T::V;
  const auto constants = T::fused_relu(pk.multiplier + c0, pk.right + c0, sp.zero_point_value);
  const V clamp_min = sp.clamp_min, clamp_max = sp.clamp_max;
  for (int p = 0; p < count; ++p) {
    const V v = T::min(T::max(T::requantize_relu(acc[p], constants), clamp_min), clamp_max);
    T::store_u8(out + p * out_pixel_step, v, n);
  }
}

template <class T, Epilogue E>
using StoreBlockFn = void (*)(const typename T::V*, int, int, int, uint8_t*, int64_t, const uint8_t*, int64_t,
                              const PackedView<T>&, const StageParams<T>&);

// The store_block variant of a call's flags (index: left shift · 4 + saturating multiply · 2 + fast residual).
template <class T, Epilogue E>
inline StoreBlockFn<T, E> store_block_for(const PackedView<T>& pk, const StageParams<T>& sp) {
  static constexpr StoreBlockFn<T, E> kVariants[8] = {
      store_block<T, E, false, false, false>, store_block<T, E, false, false, true>,
      store_block<T, E, false, true, false>,  store_block<T, E, false, true, true>,
      store_block<T, E, true, false, false>,  store_block<T, E, true, false, true>,
      store_block<T, E, true, true, false>,   store_block<T, E, true, true, true>};
  if constexpr (E == Epilogue::u8 && has_fused_relu<T>)
    if (sp.relu && pk.right_shifts_only && !pk.int_min_multiplier) return store_block_relu<T>;
  const bool fast = E == Epilogue::u8_residual && sp.r_fast;
  return kVariants[(pk.any_left_shift ? 4 : 0) + (pk.int_min_multiplier ? 2 : 0) + (fast ? 1 : 0)];
}

// Traits that set kOutOfLineStage (AVX-512: 32 registers, 24-accumulator tiles) take the output stage out of
// line (store_block); the others keep it unrolled in the tile, which measured 1–5 % faster with AVX-VNNI's
// 12-accumulator ymm tiles (16 registers, ≤ 6 pixels per call to amortise the call over).
template <class T>
inline constexpr bool out_of_line_stage = requires {
  requires T::kOutOfLineStage;
};

// Output stage of a tile.
template <class T, int OCB, int P, Epilogue E>
inline void store_tile(typename T::V (&acc)[OCB][P], const TileArgs& a, const PackedView<T>& pk,
                       const StageParams<T>& sp) {
  using V = typename T::V;
  if constexpr (E != Epilogue::f32_heads && out_of_line_stage<T>) {
    const StoreBlockFn<T, E> store = store_block_for<T, E>(pk, sp);
    // A copy: were acc's own address passed, it would escape and the tile's loop would keep it in memory.
    V spilled[OCB][P];
#pragma GCC unroll 4
    for (int b = 0; b < OCB; ++b)
#pragma GCC unroll 32
      for (int p = 0; p < P; ++p) spilled[b][p] = acc[b][p];
    for (int b = 0; b < OCB; ++b) {
      const int c0 = a.first_channel + b * T::kLanes;
      const int n = std::min(T::kLanes, a.out_c - c0);
      if (n <= 0) break;
      store(spilled[b], P, c0, n, a.out + b * T::kLanes, a.out_pixel_step,
            E == Epilogue::u8_residual ? a.residual + b * T::kLanes : nullptr, a.residual_pixel_step, pk, sp);
    }
    return;
  }
#pragma GCC unroll 4
  for (int b = 0; b < OCB; ++b) {
    const int c0 = a.first_channel + b * T::kLanes;
    const int n = std::min(T::kLanes, a.out_c - c0);
    if (n <= 0) break;
    if constexpr (E == Epilogue::f32_heads) {
      alignas(64) float values[T::kLanes];
      for (int p = 0; p < P; ++p) {
        T::cvt_f32_mul(acc[b][p], pk.scale + c0, values);
        for (int o = 0; o < n; ++o) a.planes[c0 + o][p * a.plane_pixel_step] = values[o];
      }
    } else {
      const V mult = T::load(pk.multiplier + c0), left = T::load(pk.left + c0), right = T::load(pk.right + c0);
      const V mask = T::load(pk.round_mask + c0), threshold = T::load(pk.round_threshold + c0);
#pragma GCC unroll 32
      for (int p = 0; p < P; ++p) {
        V v = pk.any_left_shift
                  ? requantize<T, true>(acc[b][p], mult, left, right, mask, threshold, pk.int_min_multiplier)
                  : requantize<T, false>(acc[b][p], mult, left, right, mask, threshold, pk.int_min_multiplier);
        if constexpr (E == Epilogue::u8_residual) {
          const V r = T::sub(T::load_u8(a.residual + p * a.residual_pixel_step + b * T::kLanes, n), sp.r_zero_point);
          const V rq = sp.r_fast ? T::srdhm_unsaturated(T::shift_left(r, sp.r_left_count), sp.r_mult)
                       : sp.r_left_shift
                           ? requantize<T, true>(r, sp.r_mult, sp.r_left, sp.r_right, sp.r_mask, sp.r_threshold)
                           : requantize<T, false>(r, sp.r_mult, sp.r_left, sp.r_right, sp.r_mask, sp.r_threshold);
          v = T::rdbp(T::add(v, rq), sp.fine_shift, sp.fine_mask, sp.fine_threshold);
        }
        v = T::min(T::max(T::add(v, sp.zero_point), sp.clamp_min), sp.clamp_max);
        T::store_u8(a.out + p * a.out_pixel_step + b * T::kLanes, v, n);
      }
    }
  }
}

}  // namespace
}  // namespace grconv::kernels::int8
