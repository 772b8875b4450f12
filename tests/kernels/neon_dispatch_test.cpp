// aarch64 ISA selection: the hwcap probe, the dispatch table of every NEON ISA, and a clear error (never
// SIGILL) for an extension the core lacks. Under qemu the core is chosen per run (scripts/cross_test.sh sets
// GRCONV_EXPECT_BEST_ISA to what that -cpu must select); elsewhere the suite is skipped.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "kernels/cpu/cpu_features.hpp"
#include "kernels/int8/dispatch.hpp"

namespace grconv::kernels {
namespace {

constexpr Isa kNeonIsas[] = {Isa::neon, Isa::neon_dotprod, Isa::neon_i8mm};

[[maybe_unused]] bool ends_with(const char* s, const std::string& tail) {
  const std::string v = s ? s : "";
  return v.size() >= tail.size() && v.compare(v.size() - tail.size(), tail.size(), tail) == 0;
}

#if defined(__aarch64__)
TEST(NeonDispatch, FeaturesImplyEachOtherAsOnRealCores) {
  const CpuFeatures& f = cpu_features();
  EXPECT_TRUE(f.neon) << "every ARMv8-A Linux system has Advanced SIMD";
  EXPECT_TRUE(!f.i8mm || f.dotprod) << "no core has I8MM without the dot product";
  EXPECT_FALSE(f.avx2 || f.avx512f) << "x86 flags on an ARM core";
  for (Isa isa : kNeonIsas) EXPECT_TRUE(isa_built(isa)) << isa_name(isa);
  EXPECT_FALSE(isa_built(Isa::avx2));
}

TEST(NeonDispatch, EveryAvailableIsaRunsItsOwnKernels) {
  for (Isa isa : kNeonIsas) {
    if (!isa_supported_by_cpu(isa)) continue;
    ASSERT_TRUE(int8::int8_isa_registered(isa)) << isa_name(isa);
    const int8::Int8Kernels& t = int8::int8_kernels(isa);
    const std::string tail = std::string("__") + isa_name(isa);
    EXPECT_EQ(t.isa, isa);
    EXPECT_TRUE(ends_with(t.conv.name, tail)) << t.conv.name;
    EXPECT_TRUE(ends_with(t.conv_transpose.name, tail)) << t.conv_transpose.name;
    EXPECT_TRUE(ends_with(t.heads.name, tail)) << t.heads.name;
    EXPECT_TRUE(ends_with(t.quantize_input_name, tail)) << t.quantize_input_name;
  }
}

// Users see which path runs: the I8MM convolutions name usmmla (with usdot for < 8 input channels), the
// heads usdot; the older ISAs never claim it.
TEST(NeonDispatch, I8mmConvolutionsNameTheMatrixMultiplyPath) {
  for (Isa isa : kNeonIsas) {
    if (!isa_supported_by_cpu(isa)) continue;
    const int8::Int8Kernels& t = int8::int8_kernels(isa);
    const bool i8mm = isa == Isa::neon_i8mm;
    EXPECT_EQ(std::string(t.conv.name).find("usmmla") != std::string::npos, i8mm) << t.conv.name;
    EXPECT_EQ(std::string(t.conv_transpose.name).find("usmmla") != std::string::npos, i8mm) << t.conv_transpose.name;
    EXPECT_EQ(std::string(t.heads.name).find("usmmla"), std::string::npos) << t.heads.name;
    if (i8mm) {
      EXPECT_NE(std::string(t.conv.name).find("usdot"), std::string::npos) << t.conv.name;
      EXPECT_NE(std::string(t.heads.name).find("usdot"), std::string::npos) << t.heads.name;
    }
  }
}

TEST(NeonDispatch, MissingExtensionIsAClearErrorNotSigill) {
  for (Isa isa : kNeonIsas) {
    if (isa_supported_by_cpu(isa)) continue;
    try {
      int8::int8_kernels(isa);
      ADD_FAILURE() << isa_name(isa) << " returned kernels on a core without it";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("not supported by this CPU"), std::string::npos) << e.what();
    }
    EXPECT_THROW(resolve_isa(isa_name(isa)), std::invalid_argument);
  }
}

TEST(NeonDispatch, EmulatedCoreSelectsTheExpectedIsa) {
  const char* want = std::getenv("GRCONV_EXPECT_BEST_ISA");
  if (!want || !*want) GTEST_SKIP() << "GRCONV_EXPECT_BEST_ISA is not set (scripts/cross_test.sh sets it per -cpu)";
  EXPECT_STREQ(isa_name(best_available_isa()), want) << describe_cpu_features();
  EXPECT_STREQ(isa_name(int8::int8_kernels("auto").isa), want);
}
#else
TEST(NeonDispatch, NotBuiltOffArm) {
  for (Isa isa : kNeonIsas) {
    EXPECT_FALSE(isa_built(isa)) << isa_name(isa);
    EXPECT_THROW(resolve_isa(isa_name(isa)), std::invalid_argument);
  }
}
#endif

}  // namespace
}  // namespace grconv::kernels
