// The peak loops of bench/peak: the lane sum that keeps their results alive wraps instead of overflowing
// (worst-case lanes), and every loop this CPU runs does the operations it reports. Under the asan preset
// (clang -fsanitize=undefined, no recovery) a signed overflow anywhere in a loop aborts this test.
#include <gtest/gtest.h>

#include <climits>
#include <cstdint>
#include <string>
#include <vector>

#include "bench/peak/peak.hpp"
#include "bench/peak/peak_loops.hpp"
#include "kernels/cpu/cpu_features.hpp"
#include "kernels/threading/thread_pool.hpp"

namespace grconv::bench {
namespace {

TEST(PeakLaneSum, WrapsModulo2To32OverWorstCaseLanes) {
  const std::vector<int32_t> max8(8, INT32_MAX), max16(16, INT32_MAX), min16(16, INT32_MIN), min8(8, INT32_MIN);
  EXPECT_EQ(detail::wrapping_lane_sum(max8), -8);    // 8 · (2^31 − 1) = 2^34 − 8 ≡ −8
  EXPECT_EQ(detail::wrapping_lane_sum(max16), -16);  // 2^35 − 16 ≡ −16
  EXPECT_EQ(detail::wrapping_lane_sum(min16), 0);    // 16 · −2^31 = −2^35 ≡ 0
  EXPECT_EQ(detail::wrapping_lane_sum(min8), 0);
  EXPECT_EQ(detail::wrapping_lane_sum(std::vector<int32_t>{INT32_MAX, 1}), INT32_MIN);
  EXPECT_EQ(detail::wrapping_lane_sum(std::vector<int32_t>{INT32_MIN, -1}), INT32_MAX);
  EXPECT_EQ(detail::wrapping_lane_sum(std::vector<int32_t>{INT32_MAX, INT32_MIN, 5, -5}), -1);
  EXPECT_EQ(detail::wrapping_lane_sum(std::vector<int32_t>{}), 0);
  EXPECT_EQ(detail::wrapping_lane_sum(std::vector<int32_t>{1, 2, 3, -4}), 2);  // no overflow: the plain sum
}

uint64_t ops_per_block(PeakLoop loop) {
  switch (loop) {
    case PeakLoop::vnni_zmm: return 16 * 64;
    case PeakLoop::vnni_ymm: return 12 * 32;
    case PeakLoop::maddubs_ymm: return 4 * 32;
    case PeakLoop::fma_zmm: return 16 * 16 * 2;
    case PeakLoop::fma_ymm: return 12 * 8 * 2;
  }
  return 0;
}

// The int8 loops' lane sums pass INT32_MAX (vnni_ymm: 96 lanes starting at 2^24 or 2^25 each, from one
// block on), so the sums must wrap.
TEST(PeakLoops, EveryAvailableLoopRunsAndCountsItsOperations) {
  int ran = 0;
  std::string skipped;
  for (const PeakLoopInfo& info : peak_loops()) {
    if (!peak_loop_available(info.loop)) {
      skipped += std::string(" ") + info.name;
      continue;
    }
    for (uint64_t blocks : {uint64_t{1}, uint64_t{1000}, uint64_t{1} << 20})
      EXPECT_EQ(run_peak_loop(info.loop, blocks), blocks * ops_per_block(info.loop)) << info.name;
    ++ran;
  }
  if (ran == 0) GTEST_SKIP() << "no peak loop is built and supported here (" << kernels::describe_cpu_features() << ")";
  if (!skipped.empty()) std::printf("not run here (not built or not supported):%s\n", skipped.c_str());
}

TEST(PeakLoops, MeasuredPeakIsPositiveExactlyWhenAvailable) {
  kernels::ThreadPool pool(1);
  for (const PeakLoopInfo& info : peak_loops()) {
    const double g = measure_peak(info.loop, pool, 0.002, 1);
    if (peak_loop_available(info.loop)) EXPECT_GT(g, 0.0) << info.name;
    else EXPECT_EQ(g, 0.0) << info.name;
  }
}

TEST(PeakLoops, EachInt8IsaNamesTheLoopItsKernelsAreBuiltFrom) {
  PeakLoop loop = PeakLoop::fma_ymm;
  EXPECT_FALSE(int8_peak_loop_for(kernels::Isa::scalar, loop));
  ASSERT_TRUE(int8_peak_loop_for(kernels::Isa::avx512vnni, loop));
  EXPECT_EQ(loop, PeakLoop::vnni_zmm);
  ASSERT_TRUE(int8_peak_loop_for(kernels::Isa::avxvnni, loop));
  EXPECT_EQ(loop, PeakLoop::vnni_ymm);
  ASSERT_TRUE(int8_peak_loop_for(kernels::Isa::avx2, loop));
  EXPECT_EQ(loop, PeakLoop::maddubs_ymm);
  for (const PeakLoopInfo& info : peak_loops()) EXPECT_EQ(peak_loop_info(info.loop).loop, info.loop);
}

}  // namespace
}  // namespace grconv::bench
