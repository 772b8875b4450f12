// The committed default model (models/, trained by the project itself: docs/training.md) is what a fresh
// install runs: it must load through the same path as the demo and the edge node, carry its provenance, and
// find the grasps of the bundled sample scenes (synthetic, never seen in training: seed 7) in float and int8.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "model/runtime/io/grasp_dataset.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/tools/metric/evaluation.hpp"
#include "model/runtime/network.hpp"
#include "model/base/paths.hpp"

namespace grconv {
namespace {

const std::string kModels = std::string(GRCONV_SOURCE_DIR) + "/models/";
const std::string kScenes = std::string(GRCONV_SOURCE_DIR) + "/scenes";

TEST(BundledModel, DefaultPathIsTheInt8ModelAndBothFilesCarryTheirProvenance) {
  EXPECT_EQ(std::filesystem::canonical(default_model_path()),
            std::filesystem::canonical(kModels + "default_int8.grcv"));

  const ModelFile float_file = read_model_file(kModels + "default.grcv");
  EXPECT_EQ(float_file.kind, ModelKind::float32);
  EXPECT_EQ(float_file.arch.channels, 16);
  EXPECT_EQ(float_file.arch.input_channels, 4);
  ASSERT_TRUE(float_file.metadata.contains("training")) << "the default model must be our own training's result";
  // Stage 14 of docs/training.md: width target /150, C = 16, fine-tuned on a layout of real Cornell frames and
  // synthetic scenes whose folders the model file records (the dataset is recorded as its layout, Cornell).
  EXPECT_EQ(float_file.metadata["training"]["options"]["width_norm"], 150.0);
  EXPECT_EQ(float_file.metadata["training"]["options"]["channels"], 16);
  ASSERT_TRUE(float_file.metadata["training"].contains("data"));
  EXPECT_GT(float_file.metadata["training"]["data"]["train"]["folders"].size(), 1u);
  // Both files tell the corrected decoder the width scale they were trained at.
  EXPECT_EQ(float_file.metadata["decode"]["width_scale"], 150.0);

  const ModelFile int8_file = read_model_file(kModels + "default_int8.grcv");
  EXPECT_EQ(int8_file.kind, ModelKind::int8);
  EXPECT_EQ(int8_file.arch.channels, 16);
  ASSERT_TRUE(int8_file.metadata.contains("int8") && int8_file.metadata["int8"].contains("calibration"));
  EXPECT_EQ(int8_file.metadata["int8"]["calibration"]["method"], "mse");
  EXPECT_EQ(int8_file.metadata["decode"]["width_scale"], 150.0);
}

TEST(BundledModel, FindsTheGraspsOfTheSampleScenesInFloatAndInt8) {
  const GraspDataset scenes(DatasetKind::cornell, kScenes);
  ASSERT_EQ(scenes.size(), 4u);
  std::vector<size_t> all(scenes.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  for (const char* name : {"default.grcv", "default_int8.grcv"}) {
    auto network = load_network(kModels + name);
    const EvalSummary summary = evaluate_dataset(*network, scenes, all, EvalOptions{});
    EXPECT_EQ(summary.skipped, 0) << name;
    EXPECT_EQ(summary.correct, 4) << name << ": rectangle-metric successes on the 4 sample scenes";
    for (const auto& image : summary.images) EXPECT_FALSE(image.detections.empty()) << name << " " << image.id;
  }
}

}  // namespace
}  // namespace grconv
