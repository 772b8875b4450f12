// The bundled model on real frames: `grconv eval` with models/default.grcv and models/default_int8.grcv on the
// ten Cornell frames in ../shared (pcd0190–0199, never trained on), in both decodings. The counts are the ones
// docs/training.md reports for the committed model; a retrained model that finds fewer grasps in real scenes
// must not slip in unnoticed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

namespace fs = std::filesystem;

const char* kCornellRel = "data/cornell/yoon-dongmin_Cornell-Dataset";
const std::string kModels = std::string(GRCONV_SOURCE_DIR) + "/models/";

struct RealFrameCase {
  const char* model;
  const char* decode;
  int expected_correct;  // of 10
};

// docs/training.md, The default model, Results (stage 14; the synthetic-only model before it found 1 of 10).
constexpr RealFrameCase kCases[] = {
    {"default.grcv", "parity", 8},
    {"default.grcv", "corrected", 8},
    {"default_int8.grcv", "parity", 8},
    {"default_int8.grcv", "corrected", 9},
};

TEST(BundledModelRealFrames, GrconvEvalFindsTheExpectedGraspsOnTheSharedCornellFrames) {
  GRCONV_REQUIRE_SHARED(std::string(kCornellRel) + "/pcd0199cpos.txt");
  if (!fs::exists(GRCONV_BIN_DIR "/grconv")) GTEST_SKIP() << "grconv is not built";
  const std::string root = testing::shared_path(kCornellRel);
  testing::TempDir dir;
  for (const RealFrameCase& c : kCases) {
    const std::string json = dir / (std::string(c.model) + "." + c.decode + ".json");
    const std::string cmd = std::string(GRCONV_BIN_DIR "/grconv eval --model ") + kModels + c.model +
                            " --dataset cornell --root " + root + " --decode " + c.decode + " --json " + json +
                            " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const auto summary = testing::read_json(json);
    EXPECT_EQ(summary.at("n"), 10) << c.model << " " << c.decode << ": pcd0190-0199, none skipped";
    EXPECT_EQ(summary.at("correct"), c.expected_correct)
        << c.model << " " << c.decode << ": rectangle-metric successes of 10";
  }
}

}  // namespace
}  // namespace grconv
