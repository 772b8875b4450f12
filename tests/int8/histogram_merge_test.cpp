// Regressions found by the fuzz corpus generator under UBSan (fuzz/make_corpus.cpp calibrating a C = 1 model):
// merging calibration histograms whose ranges are 2^22 or more apart overflowed int, and a NaN between finite
// activations slipped past the finiteness check into a bin index.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "model/base/error.hpp"
#include "model/tools/quant/calibration.hpp"

namespace grconv::quant {
namespace {

uint64_t total(const Histogram& h) { return std::accumulate(h.bins().begin(), h.bins().end(), uint64_t{0}); }

TEST(HistogramMerge, RangesFarApartKeepEverySampleInTheCentreBins) {
  for (float big : {4.0f, 1e20f}) {  // ratio 2^23 (overflowed int) and 2^87 (beyond any integer factor)
    Histogram wide, narrow;
    const std::vector<float> w = {-big, big / 2, big};
    const std::vector<float> n = {-1e-7f, 0.0f, 2e-7f, 3e-7f};
    wide.add(w.data(), w.size());
    narrow.add(n.data(), n.size());
    ASSERT_GE(wide.range() / narrow.range(), 0x1p22);
    const std::vector<uint64_t> before = wide.bins();
    wide.merge(narrow);
    EXPECT_EQ(wide.count(), 7u);
    EXPECT_EQ(total(wide), 7u);
    // The narrow samples lie within one wide bin of zero: bins N/2 − 1 and N/2 only.
    const size_t mid = Histogram::kBins / 2;
    EXPECT_EQ((wide.bins()[mid - 1] - before[mid - 1]) + (wide.bins()[mid] - before[mid]), 4u) << big;
    EXPECT_EQ(wide.min(), -double(big));
    EXPECT_EQ(wide.max(), double(big));
  }
}

TEST(HistogramMerge, NarrowIntoWideEqualsAddingEverythingToOne) {
  Histogram a, b, both;
  const std::vector<float> x = {-3.0f, -0.5f, 0.25f, 2.0f, 2.5f}, y = {-0.001f, 0.002f, 0.0005f};
  a.add(x.data(), x.size());
  b.add(y.data(), y.size());
  both.add(x.data(), x.size());
  both.add(y.data(), y.size());
  a.merge(b);
  EXPECT_EQ(a.bins(), both.bins());
  EXPECT_EQ(a.range(), both.range());
}

TEST(HistogramMerge, NanBetweenFiniteActivationsIsAnError) {
  Histogram h;
  const std::vector<float> v = {1.0f, std::nanf(""), 2.0f};
  EXPECT_THROW(h.add(v.data(), v.size()), Error);
  const std::vector<float> inf = {1.0f, INFINITY};
  EXPECT_THROW(h.add(inf.data(), inf.size()), Error);
}

}  // namespace
}  // namespace grconv::quant
