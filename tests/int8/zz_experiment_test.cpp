#include <gtest/gtest.h>
#include <cmath>
#include "common/shared_data.hpp"
#include "model/io/reference_weights.hpp"
#include "model/quant/calibration.hpp"
#include "model/quant/calibration_source.hpp"
#include "model/quant/quantized_model.hpp"
using namespace grconv;
namespace tu = grconv::testing;
TEST(ZZExperiment, ChannelRanges) {
  const auto w = read_weights_npz(tu::shared_path("models/grconvnet3_cornell_rgbd_ch16/weights.npz"));
  const auto folded = fold_model(w);
  quant::FrameSource cornell(tu::shared_path("data/cornell/yoon-dongmin_Cornell-Dataset"), w.arch, "cornell");
  auto fa = quant::float_activations(w.arch, folded, cornell.load(5));
  for (const auto& name : quant::int8_tensor_names(w.arch)) {
    const Tensor& t = fa.at(name); int C = int(t.dim(0)); size_t plane = size_t(t.dim(1) * t.dim(2));
    printf("%-9s", name.c_str());
    std::vector<double> r;
    for (int c = 0; c < C; ++c) { double lo = 0, hi = 0; for (size_t j = 0; j < plane; ++j) { lo = std::min(lo, double(t.data[c*plane+j])); hi = std::max(hi, double(t.data[c*plane+j])); } r.push_back(std::max(-lo, hi)); }
    std::sort(r.begin(), r.end());
    printf(" min %.3f p25 %.3f med %.3f p75 %.3f max %.3f\n", r[0], r[r.size()/4], r[r.size()/2], r[3*r.size()/4], r.back());
  }
}
