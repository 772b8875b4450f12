// The vector fixed-point primitives of every built ISA, lane by lane against fixed_point.hpp over edge values
// (INT32_MIN/MAX, ±2^30, powers of two ± 1, exact halves at every exponent) and random values.
#include <gtest/gtest.h>

#include <climits>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/int8/fixed_point.hpp"
#include "simd_test_util.hpp"

namespace grconv::testing {
namespace {

std::vector<int32_t> edge_values() {
  std::vector<int32_t> v = {INT32_MIN, INT32_MIN + 1, INT32_MIN + 2, -1, 0, 1, 2, 3, INT32_MAX, INT32_MAX - 1};
  for (int e = 1; e < 31; ++e) {
    const int32_t p = int32_t(1) << e;
    for (int32_t d : {-1, 0, 1}) {
      v.push_back(p + d);
      v.push_back(-(p + d));
    }
  }
  for (int32_t x : {12345, -12345, 1 << 30 | 1, -(1 << 30) - 1, 0x55555555, -0x55555555}) v.push_back(x);
  return v;
}

class SimdFixedPoint : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { GRCONV_REQUIRE_SIMD_SET(GetParam(), set_); }
  k8::Int8Kernels set_{};
};

TEST_P(SimdFixedPoint, SaturatingRoundingDoublingHighMul) {
  const auto edges = edge_values();
  std::vector<int32_t> a, b;
  for (int32_t x : edges)
    for (int32_t y : edges) a.push_back(x), b.push_back(y);
  std::mt19937 rng(1);
  for (int i = 0; i < 20000; ++i) a.push_back(int32_t(rng())), b.push_back(int32_t(rng()));
  while (a.size() % 16) a.push_back(0), b.push_back(0);  // whole vectors: every element goes through SIMD
  std::vector<int32_t> out(a.size());
  set_.fixed_point.srdhm(a.data(), b.data(), out.data(), a.size());
  for (size_t i = 0; i < a.size(); ++i)
    ASSERT_EQ(out[i], k8::saturating_rounding_doubling_high_mul(a[i], b[i]))
        << GetParam() << " lane " << i % 16 << ": srdhm(" << a[i] << ", " << b[i] << ")";
}

TEST_P(SimdFixedPoint, RoundingDivideByPowerOfTwoIncludingExactHalves) {
  std::vector<int32_t> x, e;
  for (int exponent = 0; exponent <= 31; ++exponent) {
    for (int32_t v : edge_values()) x.push_back(v), e.push_back(exponent);
    if (exponent > 0)
      for (int32_t k : {0, 1, 2, 3, 1000, -1, -2, -3, -1000}) {
        // exact halves: (2k + 1) · 2^(exponent − 1), both signs
        const int64_t half = (2 * int64_t(k) + 1) * (int64_t(1) << (exponent - 1));
        if (half >= INT32_MIN && half <= INT32_MAX) x.push_back(int32_t(half)), e.push_back(exponent);
      }
  }
  std::mt19937 rng(2);
  for (int i = 0; i < 20000; ++i) x.push_back(int32_t(rng())), e.push_back(int(rng() % 32));
  while (x.size() % 16) x.push_back(7), e.push_back(1);
  std::vector<int32_t> out(x.size());
  set_.fixed_point.rounding_divide_by_pot(x.data(), e.data(), out.data(), x.size());
  for (size_t i = 0; i < x.size(); ++i)
    ASSERT_EQ(out[i], k8::rounding_divide_by_pot(x[i], e[i]))
        << GetParam() << " lane " << i % 16 << ": rounding_divide_by_pot(" << x[i] << ", " << e[i] << ")";
}

TEST_P(SimdFixedPoint, MultiplyByQuantizedMultiplierEveryShift) {
  std::vector<int32_t> x, m, s;
  const int32_t multipliers[] = {0, 1 << 30, (1 << 30) + 1, INT32_MAX, INT32_MAX - 1, 1518500250, INT32_MIN};
  for (int shift = k8::kMinShift; shift <= k8::kMaxShift; ++shift)
    for (int32_t mult : multipliers)
      for (int32_t v : edge_values()) x.push_back(v), m.push_back(mult), s.push_back(shift);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> shifts(k8::kMinShift, k8::kMaxShift);
  for (int i = 0; i < 20000; ++i)
    x.push_back(int32_t(rng())), m.push_back(int32_t(rng() | 0x40000000u) & INT32_MAX), s.push_back(shifts(rng));
  while (x.size() % 16) x.push_back(1), m.push_back(1 << 30), s.push_back(0);
  std::vector<int32_t> out(x.size());
  set_.fixed_point.multiply_by_quantized_multiplier(x.data(), m.data(), s.data(), out.data(), x.size());
  for (size_t i = 0; i < x.size(); ++i)
    ASSERT_EQ(out[i], k8::multiply_by_quantized_multiplier(x[i], m[i], s[i]))
        << GetParam() << " lane " << i % 16 << ": multiply_by_quantized_multiplier(" << x[i] << ", " << m[i] << ", "
        << s[i] << ")";
}

INSTANTIATE_TEST_SUITE_P(Isa, SimdFixedPoint, ::testing::ValuesIn(built_simd_isa_names()),
                         [](const auto& p) { return p.param; });

}  // namespace
}  // namespace grconv::testing
