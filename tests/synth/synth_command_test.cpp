// `grconv synth --setup cornell`: the measured Cornell set-up, with explicit camera options on top of it, and
// a camera.json that says its depth is range.
#include <gtest/gtest.h>

#include <chrono>
#include <algorithm>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "common/program_test.hpp"
#include "model/base/scene_camera.hpp"

namespace grconv::synth {
namespace {

using SynthCommand = grconv::testing::ProgramTest;

TEST_F(SynthCommand, CornellSetupWritesRangeDepthAndKeepsExplicitOptions) {
  const std::string out = dir / "cornell";
  auto run = start("grconv",
                   {"synth", "--setup", "cornell", "--seed", "4", "--count", "2", "--out", out, "--tilt", "50"});
  ASSERT_EQ(run->wait(std::chrono::seconds(60)), 0);
  const SceneCamera camera = read_scene_camera(out + "/camera.json");
  const SceneCamera cornell = cornell_scene_camera();
  EXPECT_EQ(camera.depth_kind, DepthKind::range);
  EXPECT_EQ(camera.fx, cornell.fx);
  EXPECT_EQ(camera.pose.height_m, cornell.pose.height_m);
  EXPECT_EQ(camera.pose.roll_deg, cornell.pose.roll_deg);
  EXPECT_EQ(camera.pose.tilt_deg, 50.0);  // given on the command line
  for (const char* file : {"/pcd0000d.tiff", "/pcd0001d.tiff", "/pcd0001r.png", "/pcd0001cpos.txt"})
    EXPECT_TRUE(std::filesystem::exists(out + file)) << file;
  // At the principal point: the table (height / cos(tilt) = 1.03 m away) or an object in front of it; the
  // default camera would read 0.72 m.
  const cv::Mat depth = cv::imread(out + "/pcd0000d.tiff", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_32FC1);
  std::vector<float> centre;
  for (int v = 237; v <= 242; ++v)
    for (int u = 317; u <= 322; ++u)
      if (depth.at<float>(v, u) > 0) centre.push_back(depth.at<float>(v, u));
  ASSERT_FALSE(centre.empty());
  std::nth_element(centre.begin(), centre.begin() + long(centre.size() / 2), centre.end());
  EXPECT_GT(centre[centre.size() / 2], 0.85f);
  EXPECT_LT(centre[centre.size() / 2], 1.05f);
}

TEST_F(SynthCommand, RefusesAnUnknownSetupOrDepthKind) {
  auto setup = start("grconv", {"synth", "--setup", "kitchen", "--seed", "4", "--count", "1", "--out", dir / "x"});
  EXPECT_NE(setup->wait(std::chrono::seconds(30)), 0);
  auto depth = start("grconv", {"synth", "--depth", "disparity", "--seed", "4", "--count", "1", "--out", dir / "y"});
  EXPECT_NE(depth->wait(std::chrono::seconds(30)), 0);
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}

}  // namespace
}  // namespace grconv::synth
