#pragma once
// Fixed-point primitives of the int8 output stages (gemmlowp's formulation, written from its documented
// semantics). Every SIMD requantization must equal these lane by lane, including the edge values
// (INT32_MIN, INT32_MAX, exact halves); tests/int8 checks the scalar versions by hand-computed cases.
//
// A real multiplier m > 0 is stored as (multiplier, shift) with m ≈ multiplier · 2^-31 · 2^shift,
// multiplier ∈ [2^30, 2^31 − 1] (or 0 for m == 0) and shift ∈ [kMinShift, kMaxShift]: shift > 0 is a left
// shift applied before the multiply, shift < 0 a rounding right shift after it (TFLite's convention).
#include <cmath>
#include <cstdint>
#include <limits>

namespace grconv::kernels::int8 {

inline constexpr int kMinShift = -31;
inline constexpr int kMaxShift = 30;

// (a · b · 2) / 2^32 rounded to nearest (ties away from zero), saturated: the one overflow case is
// a == b == INT32_MIN, which returns INT32_MAX.
inline int32_t saturating_rounding_doubling_high_mul(int32_t a, int32_t b) {
  if (a == std::numeric_limits<int32_t>::min() && b == std::numeric_limits<int32_t>::min())
    return std::numeric_limits<int32_t>::max();
  const int64_t ab = int64_t(a) * int64_t(b);
  const int64_t nudge = ab >= 0 ? (int64_t(1) << 30) : (1 - (int64_t(1) << 30));
  return int32_t((ab + nudge) / (int64_t(1) << 31));  // C++ division truncates toward zero
}

// x / 2^exponent rounded to nearest, ties away from zero; exponent ∈ [0, 31].
inline int32_t rounding_divide_by_pot(int32_t x, int exponent) {
  const int32_t mask = int32_t((int64_t(1) << exponent) - 1);
  const int32_t remainder = x & mask;
  const int32_t threshold = (mask >> 1) + (x < 0 ? 1 : 0);
  return (x >> exponent) + (remainder > threshold ? 1 : 0);  // >> of a negative is arithmetic (C++20)
}

// x · 2^exponent clamped to the int32 range; exponent ∈ [0, 30].
inline int32_t saturating_left_shift(int32_t x, int exponent) {
  const int64_t v = int64_t(x) * (int64_t(1) << exponent);
  if (v > std::numeric_limits<int32_t>::max()) return std::numeric_limits<int32_t>::max();
  if (v < std::numeric_limits<int32_t>::min()) return std::numeric_limits<int32_t>::min();
  return int32_t(v);
}

// x · multiplier · 2^-31 · 2^shift: saturating left shift (shift > 0), high multiply, rounding right
// shift (shift < 0). This is the whole "quantize down" step of every output stage.
inline int32_t multiply_by_quantized_multiplier(int32_t x, int32_t multiplier, int shift) {
  const int left = shift > 0 ? shift : 0;
  const int right = shift > 0 ? 0 : -shift;
  return rounding_divide_by_pot(saturating_rounding_doubling_high_mul(saturating_left_shift(x, left), multiplier),
                                right);
}

struct QuantizedMultiplier {
  int32_t multiplier = 0;
  int shift = 0;
};

// Encodes a real multiplier m ≥ 0 (load time only). Returns false when m is not finite or needs a left
// shift above kMaxShift; multipliers below 2^-31 · 2^kMinShift encode as zero.
inline bool quantize_multiplier(double m, QuantizedMultiplier& out) {
  out = {};
  if (!std::isfinite(m) || m < 0) return false;
  if (m == 0) return true;
  int exponent = 0;
  const double fraction = std::frexp(m, &exponent);  // m = fraction · 2^exponent, fraction ∈ [0.5, 1)
  int64_t q = int64_t(std::llround(fraction * double(int64_t(1) << 31)));
  if (q == (int64_t(1) << 31)) {
    q /= 2;
    ++exponent;
  }
  if (exponent > kMaxShift) return false;
  if (exponent < kMinShift) return true;  // below the representable range: zero
  out.multiplier = int32_t(q);
  out.shift = exponent;
  return true;
}

// The real value an encoded multiplier stands for (tests, reports).
inline double dequantize_multiplier(const QuantizedMultiplier& q) {
  return double(q.multiplier) / double(int64_t(1) << 31) * std::ldexp(1.0, q.shift);
}

}  // namespace grconv::kernels::int8
