// The fixed-point primitives of the output stages, by hand-computed values (including the edge cases every
// SIMD version must reproduce lane by lane).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "kernels/int8/fixed_point.hpp"

namespace k8 = grconv::kernels::int8;

namespace {
constexpr int32_t kMin = std::numeric_limits<int32_t>::min();
constexpr int32_t kMax = std::numeric_limits<int32_t>::max();
}  // namespace

TEST(FixedPoint, SaturatingRoundingDoublingHighMul) {
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(kMin, kMin), kMax);  // the one overflow
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(1 << 30, 1 << 30), 1 << 29);
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(1, 1 << 30), 1);    // 0.5 rounds up
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(-1, 1 << 30), 0);   // −0.5 rounds toward zero here
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(3, 1 << 30), 2);    // 1.5 → 2
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(-3, 1 << 30), -1);  // −1.5 → −1
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(-5, 1 << 30), -2);  // −2.5 → −2
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(kMax, kMax), kMax - 1);
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(kMin, kMax), kMin + 1);
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(1000, 0), 0);
  EXPECT_EQ(k8::saturating_rounding_doubling_high_mul(45, 1 << 30), 23);  // 22.5 → 23
}

TEST(FixedPoint, RoundingDivideByPowerOfTwo) {
  EXPECT_EQ(k8::rounding_divide_by_pot(5, 1), 3);    // 2.5 → 3 (ties away from zero)
  EXPECT_EQ(k8::rounding_divide_by_pot(-5, 1), -3);  // −2.5 → −3
  EXPECT_EQ(k8::rounding_divide_by_pot(-4, 1), -2);
  EXPECT_EQ(k8::rounding_divide_by_pot(7, 2), 2);    // 1.75
  EXPECT_EQ(k8::rounding_divide_by_pot(6, 2), 2);    // 1.5
  EXPECT_EQ(k8::rounding_divide_by_pot(-6, 2), -2);  // −1.5
  EXPECT_EQ(k8::rounding_divide_by_pot(-7, 2), -2);  // −1.75
  EXPECT_EQ(k8::rounding_divide_by_pot(5, 2), 1);    // 1.25
  EXPECT_EQ(k8::rounding_divide_by_pot(-5, 2), -1);
  EXPECT_EQ(k8::rounding_divide_by_pot(12345, 0), 12345);
  EXPECT_EQ(k8::rounding_divide_by_pot(kMin, 31), -1);
  EXPECT_EQ(k8::rounding_divide_by_pot(kMax, 31), 1);
  EXPECT_EQ(k8::rounding_divide_by_pot(kMax, 30), 2);
  EXPECT_EQ(k8::rounding_divide_by_pot(kMin, 30), -2);
}

TEST(FixedPoint, SaturatingLeftShift) {
  EXPECT_EQ(k8::saturating_left_shift(3, 4), 48);
  EXPECT_EQ(k8::saturating_left_shift(1 << 30, 1), kMax);
  EXPECT_EQ(k8::saturating_left_shift(-(1 << 30), 1), kMin);
  EXPECT_EQ(k8::saturating_left_shift(-(1 << 30) - 1, 1), kMin);
  EXPECT_EQ(k8::saturating_left_shift(-7, 0), -7);
  EXPECT_EQ(k8::saturating_left_shift(kMax, 30), kMax);
  EXPECT_EQ(k8::saturating_left_shift(kMin, 30), kMin);
}

TEST(FixedPoint, QuantizeMultiplierEncodings) {
  k8::QuantizedMultiplier q;
  ASSERT_TRUE(k8::quantize_multiplier(0.5, q));
  EXPECT_EQ(q.multiplier, 1 << 30);
  EXPECT_EQ(q.shift, 0);
  ASSERT_TRUE(k8::quantize_multiplier(1.0, q));
  EXPECT_EQ(q.multiplier, 1 << 30);
  EXPECT_EQ(q.shift, 1);
  ASSERT_TRUE(k8::quantize_multiplier(0.75, q));
  EXPECT_EQ(q.multiplier, 1610612736);
  EXPECT_EQ(q.shift, 0);
  ASSERT_TRUE(k8::quantize_multiplier(1.0 - 1e-12, q));  // the mantissa rounds up to 2^31: renormalised
  EXPECT_EQ(q.multiplier, 1 << 30);
  EXPECT_EQ(q.shift, 1);
  ASSERT_TRUE(k8::quantize_multiplier(0.001, q));
  EXPECT_EQ(q.shift, -9);  // 0.001 = 0.512 · 2^-9
  EXPECT_NEAR(k8::dequantize_multiplier(q), 0.001, 1e-12);
  ASSERT_TRUE(k8::quantize_multiplier(0.0, q));
  EXPECT_EQ(q.multiplier, 0);
  ASSERT_TRUE(k8::quantize_multiplier(std::ldexp(1.0, -40), q));  // below the range: zero
  EXPECT_EQ(q.multiplier, 0);
  EXPECT_FALSE(k8::quantize_multiplier(std::ldexp(1.0, 31), q));
  EXPECT_FALSE(k8::quantize_multiplier(-1.0, q));
  EXPECT_FALSE(k8::quantize_multiplier(std::numeric_limits<double>::quiet_NaN(), q));
}

TEST(FixedPoint, MultiplyByQuantizedMultiplier) {
  k8::QuantizedMultiplier q;
  ASSERT_TRUE(k8::quantize_multiplier(1.0, q));
  for (int32_t x : {0, 1, -1, 77, -77, 1 << 20, -(1 << 20)})
    EXPECT_EQ(k8::multiply_by_quantized_multiplier(x, q.multiplier, q.shift), x) << x;
  ASSERT_TRUE(k8::quantize_multiplier(0.5, q));
  EXPECT_EQ(k8::multiply_by_quantized_multiplier(45, q.multiplier, q.shift), 23);
  ASSERT_TRUE(k8::quantize_multiplier(0.25, q));  // (2^30, −1): high mul then a rounding shift by 1
  EXPECT_EQ(q.shift, -1);
  EXPECT_EQ(k8::multiply_by_quantized_multiplier(10, q.multiplier, q.shift), 3);  // 2.5 → 3
  EXPECT_EQ(k8::multiply_by_quantized_multiplier(-10, q.multiplier, q.shift), -3);
  ASSERT_TRUE(k8::quantize_multiplier(3.0, q));  // (0.75·2^31, 2): a left shift first
  EXPECT_EQ(q.shift, 2);
  EXPECT_EQ(k8::multiply_by_quantized_multiplier(7, q.multiplier, q.shift), 21);
  EXPECT_EQ(k8::multiply_by_quantized_multiplier(kMax, q.multiplier, q.shift), 1610612735);  // saturated shift, ·0.75
  // Close to exact rational rounding over a sweep: one rounding of the high multiply, one of the shift.
  for (double m : {0.0123, 0.3, 0.9999, 1.7, 12.5}) {
    ASSERT_TRUE(k8::quantize_multiplier(m, q));
    const double mq = k8::dequantize_multiplier(q);
    for (int32_t x = -5000; x <= 5000; x += 37) {
      const int32_t got = k8::multiply_by_quantized_multiplier(x, q.multiplier, q.shift);
      const double tol = 0.5 + 0.5 * std::ldexp(1.0, std::min(q.shift, 0)) + 1e-6;
      EXPECT_LE(std::abs(double(got) - double(x) * mq), tol) << "m " << m << " x " << x;
    }
  }
}
