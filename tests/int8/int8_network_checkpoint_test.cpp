// Acceptance on the real ch16 checkpoint (../shared): calibrated on the three Jacquard samples (another
// dataset: not the evaluation frames), the int8 network's maps stay close to float and the decoded top
// grasp agrees (≤ 2 px, ≤ 5°, ≤ 10 % width) on golden_0 and on the ten Cornell samples.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "common/shared_data.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/io/npy.hpp"
#include "model/tools/io/reference_weights.hpp"
#include "model/tools/quant/calibration.hpp"
#include "model/tools/quant/calibration_source.hpp"
#include "model/tools/quant/compare.hpp"
#include "model/runtime/quant/int8_executor.hpp"
#include "model/runtime/quant/int8_network.hpp"
#include "model/tools/quant/quantizer.hpp"

using namespace grconv;
namespace tu = grconv::testing;

namespace {

const char* kWeights = "models/grconvnet3_cornell_rgbd_ch16/weights.npz";
const char* kGolden = "models/grconvnet3_cornell_rgbd_ch16/golden_0.npz";
const char* kCornell = "data/cornell/yoon-dongmin_Cornell-Dataset";
const char* kJacquard = "data/jacquard/SteveHao74_ggcnn_shahao/Jacquard_Samples/Samples";

class Int8Reference : public ::testing::Test {
 protected:
  struct Shared {
    ModelWeights weights;
    std::unique_ptr<FloatModel> float_model;
    std::unique_ptr<quant::Int8Executor> int8;
  };
  static Shared* shared_;

  static void SetUpTestSuite() {
    for (const char* rel : {kWeights, kGolden, kCornell, kJacquard})
      if (!std::filesystem::exists(tu::shared_path(rel))) return;
    shared_ = new Shared;
    shared_->weights = read_weights_npz(tu::shared_path(kWeights));
    shared_->float_model = std::make_unique<FloatModel>(shared_->weights);
    quant::Calibrator cal(shared_->weights);
    quant::FrameSource calib(tu::shared_path(kJacquard), shared_->weights.arch, "jacquard");
    for (size_t i = 0; i < calib.size(); ++i) cal.add_frame(calib.load(i));
    const auto model = quant::quantize_model(shared_->weights, cal.ranges({}), {{"source", "jacquard samples"}});
    shared_->int8 = std::make_unique<quant::Int8Executor>(model, quant::int8_kernels_or_error("auto"));
  }
  static void TearDownTestSuite() {
    delete shared_;
    shared_ = nullptr;
  }
  void SetUp() override {
    for (const char* rel : {kWeights, kGolden, kCornell, kJacquard}) GRCONV_REQUIRE_SHARED(rel);
    ASSERT_NE(shared_, nullptr);
  }

  // Compares int8 with the float outputs `f` of input `x`: maps, and the top grasp in both decoders.
  // Reference ("parity") decoding: position ≤ 2 px, width ≤ 10 %, and angle ≤ 5° unless the float angle
  // field straddles the ±90° wrap there (angle_straddles_wrap: the reference's blur is then ill-conditioned);
  // corrected decoding (doubled-angle blur): all three, on every frame.
  quant::OutputComparison check_frame(const Tensor& x, const NetworkOutputs& f, const std::string& name) {
    NetworkOutputs q;
    shared_->int8->run(x, q);
    const auto c = quant::compare_outputs(f, q);
    EXPECT_GT(c.q_correlation, 0.998) << name;
    EXPECT_LT(c.pos.max_abs, 0.2) << name;
    for (DecodeMode mode : {DecodeMode::parity, DecodeMode::corrected}) {
      DecodeOptions options;
      options.mode = mode;
      GraspDecoder decoder(options);
      std::vector<Grasp> gf, gq;
      decoder.decode(f, gf);
      decoder.decode(q, gq);
      EXPECT_EQ(gf.empty(), gq.empty()) << name;
      if (gf.empty() || gq.empty()) continue;
      const auto a = quant::compare_grasps(gf[0], gq[0]);
      const bool wrap = mode == DecodeMode::parity && quant::angle_straddles_wrap(f, gf[0].row, gf[0].col);
      EXPECT_LE(a.position_px, 2.0) << name << " (" << to_string(mode) << ")";
      EXPECT_LE(a.width_rel, 0.10) << name << " (" << to_string(mode) << ")";
      if (!wrap) {
        EXPECT_LE(a.angle_deg, 5.0) << name << " (" << to_string(mode) << ")";
      }
      std::printf("%-9s %-9s Q corr %.5f  pos max %.4f  top grasp: %.2f px, %.2f deg%s, width %.2f %%\n", name.c_str(),
                  to_string(mode), c.q_correlation, c.pos.max_abs, a.position_px, a.angle_deg,
                  wrap ? " (angle at the ±90° wrap: not judged)" : "", 100 * a.width_rel);
    }
    return c;
  }
};

Int8Reference::Shared* Int8Reference::shared_ = nullptr;

}  // namespace

TEST_F(Int8Reference, GoldenInputTopGraspAgreesWithFloat) {
  // The float maps are the reference implementation's own (torch) outputs stored with the input.
  const auto arrays = read_npz(tu::shared_path(kGolden));
  NetworkOutputs f{arrays.at("pos").to_float(), arrays.at("cos").to_float(), arrays.at("sin").to_float(),
                   arrays.at("width").to_float()};
  for (Tensor* m : {&f.pos, &f.cos, &f.sin, &f.width}) m->shape = {224, 224};
  const auto c = check_frame(arrays.at("x").to_float(), f, "golden_0");
  EXPECT_LT(c.pos.mean_abs, 0.01);
}

TEST_F(Int8Reference, CornellSamplesTopGraspsAgreeWithFloat) {
  quant::FrameSource frames(tu::shared_path(kCornell), shared_->weights.arch, "cornell");
  ASSERT_EQ(frames.size(), 10u);
  quant::ComparisonSummary summary;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Tensor x = frames.load(i);
    summary.add(check_frame(x, shared_->float_model->forward(x), frames.name(i)));
  }
  std::printf("%s", summary.table().c_str());
  EXPECT_LT(summary.worst.pos.mean_abs, 0.01);
}
