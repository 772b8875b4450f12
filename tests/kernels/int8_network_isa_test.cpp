// The whole int8 GR-ConvNet3 through the real executor: every built ISA and thread count gives the same bytes
// in every activation and the same float bits in the four maps as the scalar reference, on random (but
// consistent) int8 weights and random input.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include "bench/random_int8_model.hpp"
#include "kernels/int8/dispatch.hpp"
#include "model/runtime/quant/int8_executor.hpp"
#include "simd_test_util.hpp"

namespace grconv::testing {
namespace {

Tensor random_input(int n, int h, int w, uint32_t seed) {
  Tensor t({n, h, w});
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0.0f, 0.4f);
  for (float& v : t.data) v = d(rng);
  return t;
}

void expect_same_bits(const Tensor& want, const Tensor& got, const std::string& what) {
  ASSERT_EQ(want.shape, got.shape) << what;
  for (size_t i = 0; i < want.data.size(); ++i) {
    uint32_t a, b;
    std::memcpy(&a, &want.data[i], 4);
    std::memcpy(&b, &got.data[i], 4);
    ASSERT_EQ(a, b) << what << " element " << i << ": " << got.data[i] << ", scalar " << want.data[i];
  }
}

class SimdNetwork : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { GRCONV_REQUIRE_SIMD_SET(GetParam(), set_); }
  k8::Int8Kernels set_{};
};

TEST_P(SimdNetwork, BitExactWithScalarForEveryThreadCount) {
  struct Case {
    int channels, input_channels, h, w;
  };
  for (const Case& c : {Case{8, 4, 40, 48}, Case{16, 4, 36, 28}, Case{16, 1, 32, 32}, Case{12, 3, 24, 44}}) {
    const auto model = bench::random_int8_model(c.channels, c.input_channels, uint32_t(c.channels * 7 + c.h));
    const Tensor input = random_input(c.input_channels, c.h, c.w, uint32_t(c.w));
    quant::ExecutorOptions options;
    options.height = c.h, options.width = c.w, options.keep_intermediates = true;
    quant::Int8Executor scalar(model, k8::int8_kernels(kernels::Isa::scalar), options);
    NetworkOutputs want;
    scalar.run(input, want);
    for (int threads : {1, 2, 3}) {
      options.threads = threads;
      quant::Int8Executor simd(model, k8::int8_kernels(set_.isa), options);
      NetworkOutputs got;
      simd.run(input, got);
      simd.run(input, got);  // a second frame through the same buffers
      const std::string what = GetParam() + " C=" + std::to_string(c.channels) +
                               " n=" + std::to_string(c.input_channels) + " " + std::to_string(c.h) + "x" +
                               std::to_string(c.w) + " threads " + std::to_string(threads);
      for (const auto& name : quant::int8_tensor_names(model.arch))
        ASSERT_EQ(scalar.activation_bytes(name), simd.activation_bytes(name)) << what << ": activation " << name;
      expect_same_bits(want.pos, got.pos, what + " pos");
      expect_same_bits(want.cos, got.cos, what + " cos");
      expect_same_bits(want.sin, got.sin, what + " sin");
      expect_same_bits(want.width, got.width, what + " width");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isa, SimdNetwork, ::testing::ValuesIn(built_simd_isa_names()),
                         [](const auto& p) { return p.param; });

}  // namespace
}  // namespace grconv::testing
