// The acceptance test: the real ch16 checkpoint (float model from ../shared weights.npz) on the Cornell and
// Jacquard samples gives, per image, the reference implementation's success and top grasp (parity decoding).
#include <gtest/gtest.h>

#include <future>
#include <numbers>

#include "model/tools/io/reference_weights.hpp"
#include "model/tools/metric/evaluation.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

using testing::shared_path;

const char* kCornellRel = "data/cornell/yoon-dongmin_Cornell-Dataset";
const char* kJacquardRel = "data/jacquard/SteveHao74_ggcnn_shahao/Jacquard_Samples/Samples";

void check_dataset(DatasetKind kind, const char* rel, int expected_correct, int expected_n) {
  GRCONV_REQUIRE_SHARED(testing::reference_case("reference_eval_shared.json"));
  GRCONV_REQUIRE_SHARED(std::string(rel));
  const auto ref = testing::read_json(shared_path(testing::reference_case("reference_eval_shared.json")));
  const ModelWeights weights = read_weights_npz(testing::reference_model_dir() + "/weights.npz");
  const GraspDataset dataset(kind, shared_path(rel));
  // The float reference takes ~2 s a frame: evaluate the two halves on two threads and merge.
  std::vector<size_t> halves[2];
  for (size_t i = 0; i < dataset.size(); ++i) halves[i % 2].push_back(i);
  auto run_half = [&](int h) {
    FloatNetwork network(weights);
    return evaluate_dataset(network, dataset, halves[h], {});
  };
  auto second = std::async(std::launch::async, run_half, 1);
  EvalSummary s = run_half(0);
  const EvalSummary s2 = second.get();
  s.images.insert(s.images.end(), s2.images.begin(), s2.images.end());
  s.n += s2.n;
  s.correct += s2.correct;
  s.success_rate = s.n ? double(s.correct) / s.n : 0.0;
  int matched = 0;
  for (const auto& e : ref.at("images")) {
    if (e.at("dataset") != to_string(kind)) continue;
    const auto it = std::find_if(s.images.begin(), s.images.end(),
                                 [&](const ImageResult& r) { return r.id == e.at("file_id").get<std::string>(); });
    ASSERT_NE(it, s.images.end()) << e.at("file_id");
    ASSERT_FALSE(it->skipped) << it->skip_reason;
    ++matched;
    SCOPED_TRACE(it->id);
    EXPECT_EQ(it->success, e.at("success").get<bool>());
    EXPECT_NEAR(it->best_iou, e.at("best_iou").get<double>(), 0.02);
    EXPECT_EQ(it->n_gt, e.at("n_gt").get<int>());
    if (e.contains("crop_top_left_row_col") && !e["crop_top_left_row_col"].is_null()) {
      EXPECT_EQ(it->crop.top, e["crop_top_left_row_col"][0].get<int>());
      EXPECT_EQ(it->crop.left, e["crop_top_left_row_col"][1].get<int>());
    }
    ASSERT_EQ(it->detections.size(), 1u);
    const Grasp& g = it->detections[0];
    const auto& t = e.at("top_grasp");
    EXPECT_NEAR(g.row, t.at("center_row").get<int>(), 1);
    EXPECT_NEAR(g.col, t.at("center_col").get<int>(), 1);
    EXPECT_NEAR(g.angle, t.at("angle").get<double>(), std::numbers::pi / 180);
    EXPECT_NEAR(g.length, t.at("length").get<double>(), 1.0);
    // Cornell inputs are bit-identical to the reference's; Jacquard's anti-aliased 1024→224 resize is reproduced
    // to rounding, which moves Q by up to ~1e-3.
    EXPECT_NEAR(g.quality, t.at("quality").get<double>(), kind == DatasetKind::cornell ? 1e-4 : 3e-3);
    std::printf("  %s: success %d iou %.4f (ref %.4f)  q %.6f (ref %.6f)\n", it->id.c_str(), int(it->success),
                it->best_iou, e.at("best_iou").get<double>(), g.quality, t.at("quality").get<double>());
  }
  EXPECT_EQ(matched, expected_n);
  EXPECT_EQ(s.n, expected_n);
  EXPECT_EQ(s.correct, expected_correct);
  std::printf("%s: %d/%d = %.3f (parity)\n", to_string(kind), s.correct, s.n, s.success_rate);
}

TEST(ReferenceEvaluation, CornellSamplesMatchPerImage) { check_dataset(DatasetKind::cornell, kCornellRel, 7, 10); }

TEST(ReferenceEvaluation, JacquardSamplesMatchPerImage) { check_dataset(DatasetKind::jacquard, kJacquardRel, 1, 3); }

}  // namespace
}  // namespace grconv
