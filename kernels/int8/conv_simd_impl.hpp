#pragma once
// The direct-convolution engine shared by the SIMD int8 kernels (AVX-512 VNNI, AVX-VNNI, AVX2). Included ONLY
// by conv_<isa>.cpp after it has defined its vector traits `T`; everything here lives in an anonymous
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
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "kernels/int8/dispatch.hpp"
#include "kernels/int8/fixed_point.hpp"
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

// ---- The tile ---------------------------------------------------------------------------------------------

enum class Epilogue { u8, u8_residual, f32_heads };

struct TileArgs {
  const uint8_t* in;        // activation bytes of pixel 0 of the tile at kernel tap (0, 0), step 0
  int64_t in_row_stride;    // bytes between kernel rows
  int64_t in_pixel_step;    // bytes between the inputs of consecutive tile pixels
  int taps;                 // kernel rows
  int steps;                // dot steps per kernel row
  const uint8_t* weights;   // block 0 of this tile, row 0, step 0
  size_t block_bytes;       // between channel blocks
  const int32_t* bias;      // [oc] of this sub-kernel, at the tile's first block
  int first_channel;        // of the tile's first block (indexes the per-channel arrays)
  int out_c;                // valid output channels of the layer
  uint8_t* out;             // output pixel 0 of the tile, channel first_channel (u8 epilogues)
  int64_t out_pixel_step;   // bytes between consecutive tile pixels in the output
  const uint8_t* residual;  // residual pixel 0, channel first_channel (u8_residual)
  int64_t residual_pixel_step;
  float* const* planes;      // heads: plane pointers at the tile's first pixel
  int64_t plane_pixel_step;  // floats between consecutive tile pixels
};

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
