#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"
#include "model/runtime/graph/float_model.hpp"
#include "model/runtime/io/npy.hpp"
#include "model/tools/io/reference_weights.hpp"

namespace grconv {
namespace {

ModelWeights random_weights(Architecture arch, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.1f);
  std::uniform_real_distribution<float> pos(0.5f, 1.5f);
  ModelWeights w;
  w.arch = arch;
  for (const auto& [key, shape] : expected_tensor_shapes(arch)) {
    Tensor t(shape);
    for (auto& v : t.data) v = key.ends_with("running_var") ? pos(rng) : n(rng);
    w.tensors[key] = t;
  }
  return w;
}

float max_abs_diff(const Tensor& a, const Tensor& b) {
  EXPECT_EQ(a.numel(), b.numel());
  float m = 0;
  for (size_t i = 0; i < a.data.size() && i < b.data.size(); ++i) m = std::max(m, std::abs(a.data[i] - b.data[i]));
  return m;
}

TEST(FloatModel, EveryStageHasTheDesignedShape) {
  for (int n : {1, 3, 4}) {
    const Architecture arch{4, n, 4};
    FloatModel model(random_weights(arch, 1));
    std::map<std::string, Shape> seen;
    Tensor x({n, 224, 224}, 0.1f);
    auto out = model.forward(x, [&](const std::string& stage, const Tensor& t) { seen[stage] = t.shape; });
    EXPECT_EQ(seen["conv1"], (Shape{4, 224, 224}));
    EXPECT_EQ(seen["conv2"], (Shape{8, 112, 112}));
    EXPECT_EQ(seen["conv3"], (Shape{16, 56, 56}));
    for (int r = 1; r <= 5; ++r) EXPECT_EQ(seen["res" + std::to_string(r)], (Shape{16, 56, 56}));
    EXPECT_EQ(seen["conv4"], (Shape{8, 113, 113}));
    EXPECT_EQ(seen["conv5"], (Shape{4, 225, 225}));
    EXPECT_EQ(seen["conv6"], (Shape{4, 225, 225}));
    for (const Tensor* m : {&out.pos, &out.cos, &out.sin, &out.width}) EXPECT_EQ(m->shape, (Shape{224, 224}));
  }
}

TEST(FloatModel, OutputSizeEqualsInputSizeForOtherMultiplesOfFour) {
  FloatModel model(random_weights({2, 1, 4}, 2));
  auto out = model.forward(Tensor({1, 1, 32, 48}, 0.5f));
  EXPECT_EQ(out.pos.shape, (Shape{32, 48}));
}

TEST(FloatModel, RejectsWrongInputShapes) {
  FloatModel model(random_weights({2, 4, 4}, 3));
  EXPECT_THROW(model.forward(Tensor({3, 224, 224})), Error);
  EXPECT_THROW(model.forward(Tensor({4, 222, 224})), Error);
  EXPECT_THROW(model.forward(Tensor({2, 4, 224, 224})), Error);
  EXPECT_THROW(model.forward(Tensor({4, 224})), Error);
  Tensor nan({4, 32, 32});
  nan.data[5] = std::nanf("");
  EXPECT_THROW(model.forward(nan), Error);
}

TEST(FloatModel, ParameterCountsMatchThePaper) {
  EXPECT_EQ(parameter_count({16, 4, 4}), 479156);
  EXPECT_EQ(parameter_count({32, 4, 4}), 1900900);
  EXPECT_EQ(parameter_count({32, 1, 4}), 1893124);
}

TEST(FloatModel, ReproducesTheReferenceGoldenOutputs) {
  GRCONV_REQUIRE_SHARED("models/grconvnet3_cornell_rgbd_ch16/weights.npz");
  const std::string dir = testing::reference_model_dir();
  FloatModel model(read_weights_npz(dir + "/weights.npz"));
  auto golden = read_npz(dir + "/golden_0.npz");
  auto out = model.forward(golden.at("x").to_float());
  const std::pair<const char*, const Tensor*> maps[] = {
      {"pos", &out.pos}, {"cos", &out.cos}, {"sin", &out.sin}, {"width", &out.width}};
  for (const auto& [name, t] : maps) {
    Tensor ref = golden.at(name).to_float();
    ref.shape = {224, 224};
    EXPECT_LE(max_abs_diff(*t, ref), 1e-4f) << name;
  }
}

}  // namespace
}  // namespace grconv
