// `grconv infer` on a real frame and `grconv eval` on a small folder, through the built program.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "model/runtime/format/model_file.hpp"
#include "model/tools/io/reference_weights.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

namespace fs = std::filesystem;
using testing::shared_path;

const char* kCornellRel = "data/cornell/yoon-dongmin_Cornell-Dataset";

int run(const std::string& args) {
  const std::string cmd = std::string(GRCONV_BIN_DIR "/grconv ") + args + " 2>&1";
  return std::system(cmd.c_str());
}

std::string make_reference_model(const testing::TempDir& dir) {
  const std::string path = dir / "ch16.grconv";
  write_model_file(path, make_float_model_file(read_weights_npz(testing::reference_model_dir() + "/weights.npz")));
  return path;
}

TEST(GrconvInfer, RealFrameGivesTheReferenceTopGraspAndWritesEverything) {
  GRCONV_REQUIRE_SHARED(std::string(kCornellRel) + "/pcd0190r.png");
  GRCONV_REQUIRE_SHARED(testing::golden_dir_rel() + "/weights.npz");
  if (!fs::exists(GRCONV_BIN_DIR "/grconv")) GTEST_SKIP() << "grconv is not built";
  testing::TempDir dir;
  const std::string model = make_reference_model(dir);
  const std::string base = shared_path(kCornellRel) + "/pcd0190";
  ASSERT_EQ(run("infer --model " + model + " --rgb " + base + "r.png --depth " + base + "d.tiff --grasps 3 --out " +
                (dir / "out")),
            0);
  for (const char* f : {"pos.npy", "cos.npy", "sin.npy", "width.npy", "q.npy", "angle.npy", "width_px.npy",
                        "grasps.json", "overlay.png"})
    EXPECT_TRUE(fs::exists(dir / ("out/" + std::string(f)))) << f;
  const auto j = testing::read_json(dir / "out/grasps.json");
  // The cpos file beside the frame selects the dataset's crop: the same view as `grconv eval`.
  EXPECT_EQ(j.at("crop").at("top"), 191);
  EXPECT_EQ(j.at("crop").at("left"), 163);
  ASSERT_GE(j.at("grasps").size(), 1u);
  const auto& g = j["grasps"][0];
  EXPECT_EQ(g.at("row"), 125);  // reference_eval_shared.json, pcd0190
  EXPECT_EQ(g.at("col"), 129);
  EXPECT_NEAR(g.at("angle").get<double>(), -0.11841589212417603, 1e-4);
  EXPECT_NEAR(g.at("length").get<double>(), 61.242698669433594, 1e-2);
  EXPECT_EQ(g.at("corners").size(), 4u);
  for (size_t i = 1; i < j["grasps"].size(); ++i)
    EXPECT_GE(j["grasps"][i - 1]["quality"].get<double>(), j["grasps"][i]["quality"].get<double>());
  // Bad usage fails with a reason, not a crash.
  EXPECT_NE(run("infer --model " + model + " --rgb " + base + "r.png --out " + (dir / "x")), 0);
  EXPECT_NE(run("infer --model " + model + " --rgb " + base + "r.png --depth " + base + "d.tiff --decode odd --out " +
                (dir / "x")),
            0);
}

TEST(GrconvEval, SmallFolderWithAMalformedImage) {
  GRCONV_REQUIRE_SHARED(std::string(kCornellRel) + "/pcd0191r.png");
  GRCONV_REQUIRE_SHARED(testing::golden_dir_rel() + "/weights.npz");
  if (!fs::exists(GRCONV_BIN_DIR "/grconv")) GTEST_SKIP() << "grconv is not built";
  testing::TempDir dir;
  const std::string model = make_reference_model(dir);
  const std::string data = dir / "cornell";
  fs::create_directories(data);
  for (const char* id : {"pcd0190", "pcd0191"})
    for (const char* suffix : {"cpos.txt", "d.tiff", "r.png"})
      fs::create_symlink(shared_path(kCornellRel) + "/" + id + suffix, data + "/" + id + suffix);
  for (const char* suffix : {"d.tiff", "r.png"})
    fs::create_symlink(shared_path(kCornellRel) + "/pcd0190" + suffix, data + "/pcd0192" + suffix);
  testing::write_text(data + "/pcd0192cpos.txt", "1 2\n3 4\nNaN NaN\n5 6\n");
  ASSERT_EQ(run("eval --model " + model + " --dataset cornell --root " + data + " --json " + (dir / "r.json") +
                " --failures " + (dir / "fail")),
            0);
  const auto j = testing::read_json(dir / "r.json");
  EXPECT_EQ(j.at("n"), 2);
  EXPECT_EQ(j.at("skipped"), 1);
  EXPECT_DOUBLE_EQ(j.at("success_rate").get<double>(), 0.5);  // pcd0190 succeeds, pcd0191 fails (reference)
  ASSERT_EQ(j.at("per_image").size(), 3u);
  EXPECT_TRUE(j["per_image"][2].at("skipped").get<bool>());
  EXPECT_NE(j["per_image"][2].at("reason").get<std::string>().find("pcd0192cpos.txt:3"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "r.csv"));
  EXPECT_TRUE(fs::exists(dir / "fail/pcd0191.png"));
  EXPECT_NE(run("eval --model " + model + " --dataset coco --root " + data), 0);
  EXPECT_NE(run("eval --model " + model + " --dataset cornell --root " + (dir / "empty")), 0);
}

}  // namespace
}  // namespace grconv
