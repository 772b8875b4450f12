// Acceptance on the real ch16 checkpoint (../shared): calibrated on the Jacquard samples (not the evaluation
// frames), the int8 network's maps stay close to float and the decoded top grasp agrees (≤ 2 px, ≤ 5°,
// ≤ 10 % width) on golden_0 and on the ten Cornell samples.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "common/shared_data.hpp"
#include "model/decode/grasp_decoder.hpp"
#include "model/io/npy.hpp"
#include "model/io/reference_weights.hpp"
#include "model/quant/calibration.hpp"
#include "model/quant/calibration_source.hpp"
#include "model/quant/compare.hpp"
#include "model/quant/int8_executor.hpp"
#include "model/quant/int8_network.hpp"
#include "model/quant/quantizer.hpp"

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

  // Runs both executors on one input, checks the maps and the top grasp, returns the comparison.
  quant::OutputComparison check_frame(const Tensor& x, const std::string& name) {
    const NetworkOutputs f = shared_->float_model->forward(x);
    NetworkOutputs q;
    shared_->int8->run(x, q);
    const auto c = quant::compare_outputs(f, q);
    EXPECT_GT(c.q_correlation, 0.98) << name;
    GraspDecoder decoder;
    std::vector<Grasp> gf, gq;
    decoder.decode(f, gf);
    decoder.decode(q, gq);
    EXPECT_EQ(gf.empty(), gq.empty()) << name;
    if (!gf.empty() && !gq.empty()) {
      const auto a = quant::compare_grasps(gf[0], gq[0]);
      EXPECT_TRUE(a.within(2.0, 5.0, 0.10)) << name << ": top grasp moved " << a.position_px << " px, "
                                            << a.angle_deg << " deg, width " << 100 * a.width_rel << " %";
      std::printf("%-10s Q corr %.5f  pos max %.4f  top grasp Δ %.2f px %.2f deg %.2f %%\n", name.c_str(),
                  c.q_correlation, c.pos.max_abs, a.position_px, a.angle_deg, 100 * a.width_rel);
    }
    return c;
  }
};

Int8Reference::Shared* Int8Reference::shared_ = nullptr;

}  // namespace

TEST_F(Int8Reference, GoldenInputTopGraspAgreesWithFloat) {
  const auto arrays = read_npz(tu::shared_path(kGolden));
  const Tensor x = arrays.at("x").to_float();
  const auto c = check_frame(x, "golden_0");
  EXPECT_LT(c.pos.max_abs, 0.15);
  EXPECT_LT(c.pos.mean_abs, 0.02);
}

TEST_F(Int8Reference, CornellSamplesTopGraspsAgreeWithFloat) {
  quant::FrameSource frames(tu::shared_path(kCornell), shared_->weights.arch, "cornell");
  ASSERT_EQ(frames.size(), 10u);
  quant::ComparisonSummary summary;
  for (size_t i = 0; i < frames.size(); ++i) summary.add(check_frame(frames.load(i), frames.name(i)));
  std::printf("%s", summary.table().c_str());
  EXPECT_GT(summary.worst.q_correlation, 0.98);
}
