// LibTorch training (only built with -DGRCONV_WITH_TRAINING=ON): the network matches the float reference
// executor weight for weight, augmentation moves image and rectangles together, and a short run on a tiny
// synthetic set lowers the loss, checkpoints, resumes and writes a loadable model file.
#ifdef GRCONV_HAVE_TRAINING
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <torch/torch.h>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/graph/float_model.hpp"
#include "model/tools/synth/scene_generator.hpp"
#include "model/tools/train/grconv_net.hpp"
#include "model/tools/train/trainer.hpp"
#include "model/tools/train/training_samples.hpp"

namespace grconv::train {
namespace {

namespace fs = std::filesystem;

torch::Tensor to_torch(const Tensor& t) {
  return torch::from_blob(const_cast<float*>(t.ptr()), std::vector<int64_t>(t.shape.begin(), t.shape.end()),
                          torch::kFloat32)
      .clone();
}

TEST(GrConvNet, ParameterNamesAndCountMatchTheArchitecture) {
  for (int c : {8, 16, 32}) {
    const Architecture arch{c, 4, 4};
    GrConvNet net(arch, 0.1);
    int64_t n = 0;
    for (const auto& p : net->parameters()) n += p.numel();
    EXPECT_EQ(n, parameter_count(arch)) << "C=" << c;
    const ModelWeights w = net->export_weights();  // validates names and shapes
    EXPECT_EQ(w.tensors.size(), expected_tensor_shapes(arch).size());
  }
  // The reference's published parameter counts (docs/contract.md, "The network").
  int64_t n16 = 0;
  for (const auto& p : GrConvNet(Architecture{16, 4, 4}, 0.0)->parameters()) n16 += p.numel();
  EXPECT_EQ(n16, 479156);
}

TEST(GrConvNet, EvalOutputEqualsTheFloatReferenceExecutor) {
  torch::manual_seed(7);
  const Architecture arch{8, 4, 4};
  GrConvNet net(arch, 0.1);
  reference_init(*net);
  // A few training-mode passes give BatchNorm non-trivial running statistics.
  {
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) net->forward(torch::randn({2, 4, 32, 32}) * 0.5 + 0.1);
  }
  net->eval();
  const torch::Tensor x = torch::randn({1, 4, 36, 32});
  const auto out = net->forward(x);
  const FloatModel reference(net->export_weights());
  Tensor input({4, 36, 32});
  std::memcpy(input.ptr(), x.contiguous().data_ptr<float>(), sizeof(float) * size_t(input.numel()));
  const NetworkOutputs ref = reference.forward(input);
  const Tensor* maps[4] = {&ref.pos, &ref.cos, &ref.sin, &ref.width};
  for (size_t h = 0; h < 4; ++h) {
    const torch::Tensor expected = to_torch(*maps[h]).reshape({1, 1, 36, 32});
    const double diff = (out[h] - expected).abs().max().item<double>();
    const double scale = expected.abs().max().item<double>();
    EXPECT_LT(diff, 1e-4 * std::max(1.0, scale)) << kHeadNames[h];
  }
}

TEST(GrConvNet, ImportIsTheInverseOfExport) {
  torch::manual_seed(3);
  GrConvNet a(Architecture{4, 1, 4}, 0.0), b(Architecture{4, 1, 4}, 0.0);
  reference_init(*a);
  b->import_weights(a->export_weights());
  a->eval();
  b->eval();
  const torch::Tensor x = torch::randn({1, 1, 16, 16});
  EXPECT_TRUE(torch::equal(a->forward(x)[0], b->forward(x)[0]));
  GrConvNet c(Architecture{8, 1, 4}, 0.0);
  EXPECT_THROW(c->import_weights(a->export_weights()), Error);
}

TEST(Augmentation, RotatingTheFrameMovesPixelsWithTheRectangles) {
  RgbdFrame f;
  f.depth = cv::Mat(40, 60, CV_32FC1, cv::Scalar(1.0f));
  f.rgb = cv::Mat(40, 60, CV_8UC3, cv::Scalar(10, 10, 10));
  f.depth.at<float>(12, 30) = 0.5f;  // row 12, col 30
  for (int q = 0; q < 4; ++q) {
    RgbdFrame r;
    rotate_frame(f, q, 20, 25, r);
    GraspRectangles rect(1);
    for (auto& p : rect[0].points) p = {12, 30};
    rotate_rectangles(rect, q * std::numbers::pi / 2, 20, 25);
    const int row = int(std::lround(rect[0].points[0].row)), col = int(std::lround(rect[0].points[0].col));
    EXPECT_FLOAT_EQ(r.depth.at<float>(row, col), 0.5f) << "quarter turns " << q;
  }
  // 90° anticlockwise on screen: a point right of the centre goes above it (not below: clockwise).
  RgbdFrame r;
  rotate_frame(f, 1, 12, 20, r);
  EXPECT_FLOAT_EQ(r.depth.at<float>(2, 20), 0.5f);
  EXPECT_FLOAT_EQ(r.depth.at<float>(22, 20), 1.0f);
  EXPECT_EQ(r.rgb.size(), f.rgb.size());
}

class TinySynthetic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new grconv::testing::TempDir();
    const synth::SceneGenerator gen(77);
    RgbdFrame f;
    std::vector<synth::SceneGrasp> g;
    for (int i = 0; i < 8; ++i) {
      gen.render(i, f, &g);
      synth::write_cornell_scene(dir_->str(), i, f.rgb, f.depth, g);
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TrainOptions tiny_options(const std::string& out_dir) {
    TrainOptions o;
    o.root = dir_->str();
    o.val_root = dir_->str();
    o.channels = 4;
    o.input_size = 64;
    o.epochs = 1;
    o.steps_per_epoch = 30;
    o.batch_size = 4;
    o.dropout = 0.0;
    o.val_limit = 2;
    o.threads = 2;
    o.seed = 5;
    o.augment = false;
    o.checkpoint_dir = out_dir + "/ckpt";
    o.out = out_dir + "/model.grcv";
    return o;
  }
  static grconv::testing::TempDir* dir_;
};
grconv::testing::TempDir* TinySynthetic::dir_ = nullptr;

TEST_F(TinySynthetic, SamplesHaveTheNetworkShapeAndTargetsInRange) {
  const GraspDataset ds(DatasetKind::cornell, dir_->str(), 64);
  ASSERT_EQ(ds.size(), 8u);
  SampleMaker maker(ds, InputMode::rgbd);
  Tensor input;
  GraspTargets t;
  GraspRectangles gt;
  for (int q = 0; q < 4; ++q) {
    maker.make(size_t(q), {q, q == 3 ? 0.6 : 1.0}, input, t, gt);
    EXPECT_EQ(input.shape, (Shape{4, 64, 64}));
    ASSERT_EQ(t.pos.shape, (Shape{64, 64}));
    double on = 0;
    for (int64_t i = 0; i < t.pos.numel(); ++i) {
      on += t.pos.data[size_t(i)];
      ASSERT_GE(t.width.data[size_t(i)], 0.0f);
      ASSERT_LE(t.width.data[size_t(i)], 1.0f);
      ASSERT_NEAR(t.cos.data[size_t(i)] * t.cos.data[size_t(i)] + t.sin.data[size_t(i)] * t.sin.data[size_t(i)], 1.0,
                  1e-5);
    }
    EXPECT_GT(on, 0) << "some grasp pixels inside the crop";
  }
}

TEST_F(TinySynthetic, AShortRunLowersTheLossCheckpointsResumesAndExports) {
  grconv::testing::TempDir out;
  TrainOptions o = tiny_options(out.str());
  const TrainResult r = train_model(o);
  ASSERT_EQ(r.history.size(), 1u);
  EXPECT_EQ(r.history[0].steps, 2);  // 8 images / batch 4: one pass = 2 steps (the reference's epoch)

  // Many steps on the same two batches (no augmentation): the loss must fall clearly.
  o.epochs = 8;
  o.resume = true;
  std::vector<double> epoch_loss;
  const TrainResult resumed = train_model(o, [&](const TrainProgress& p) {
    if (p.finished) epoch_loss.push_back(p.finished->train_loss.total);
  });
  ASSERT_EQ(resumed.history.size(), 8u);  // epoch 1 from the first run + 7 resumed
  EXPECT_EQ(resumed.history[0].train_loss.total, r.history[0].train_loss.total);
  ASSERT_EQ(epoch_loss.size(), 7u);
  std::printf("loss: epoch 1 %.4f, epoch 8 %.4f\n", r.history[0].train_loss.total, epoch_loss.back());
  EXPECT_LT(epoch_loss.back(), 0.6 * r.history[0].train_loss.total)
      << "first " << r.history[0].train_loss.total << " last " << epoch_loss.back();
  EXPECT_TRUE(fs::exists(out / "ckpt/epoch_08.pt"));
  EXPECT_TRUE(fs::exists(out / "ckpt/state.json"));

  const ModelFile file = read_model_file(out / "model.grcv");
  EXPECT_EQ(file.kind, ModelKind::float32);
  EXPECT_EQ(file.arch.channels, 4);
  EXPECT_EQ(file.metadata.at("training").at("best_epoch").get<int>(), resumed.best_epoch);
  EXPECT_NO_THROW(FloatModel(float_weights_from_model_file(file)));
}

// The cosine schedule starts at --lr, ends at --lr-min on the run's last step, is halfway at its middle and
// never rises; a resumed run gets the same rate for the same step because it depends on (epoch, step) only.
TEST(LearningRate, CosineFallsFromTheRateToTheMinimumOverTheRun) {
  TrainOptions o;
  o.learning_rate = 1e-3;
  o.min_learning_rate = 1e-5;
  o.epochs = 4;
  EXPECT_EQ(scheduled_learning_rate(o, 3, 7, 10), 1e-3);  // constant: the reference
  o.schedule = TrainOptions::Schedule::cosine;
  EXPECT_DOUBLE_EQ(scheduled_learning_rate(o, 1, 1, 10), 1e-3);
  EXPECT_DOUBLE_EQ(scheduled_learning_rate(o, 4, 10, 10), 1e-5);
  EXPECT_NEAR(scheduled_learning_rate(o, 2, 10, 11) + scheduled_learning_rate(o, 3, 2, 11), 1e-3 + 1e-5, 1e-9);
  double before = 1;
  for (int epoch = 1; epoch <= 4; ++epoch)
    for (int step = 1; step <= 10; ++step) {
      const double lr = scheduled_learning_rate(o, epoch, step, 10);
      EXPECT_LE(lr, before);
      before = lr;
    }
  o.min_learning_rate = 2e-3;
  EXPECT_THROW(validate_train_options([&] {
                 TrainOptions bad = o;
                 bad.root = "somewhere";
                 return bad;
               }()),
               Error);
}

TEST_F(TinySynthetic, ResumeRefusesADifferentArchitectureAndBadOptions) {
  grconv::testing::TempDir out;
  TrainOptions o = tiny_options(out.str());
  o.steps_per_epoch = 1;
  train_model(o);
  o.channels = 8;
  o.resume = true;
  o.epochs = 2;
  EXPECT_THROW(train_model(o), Error);
  TrainOptions bad = tiny_options(out.str());
  bad.input_size = 66;
  EXPECT_THROW(train_model(bad), Error);
  bad = tiny_options(out.str());
  bad.root = out / "nothing-here";
  EXPECT_THROW(train_model(bad), Error);
}

}  // namespace
}  // namespace grconv::train
#endif  // GRCONV_HAVE_TRAINING
