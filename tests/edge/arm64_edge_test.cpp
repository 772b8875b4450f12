// Acceptance: the aarch64 grconv-edge, running under qemu-user, publishes over loopback DDS to
// subscribers on this x86-64 machine, and its grasps equal what the x86-64 node computes for the same frames
// (the int8 kernels are bit-exact across ISAs; only the float pre/post-processing may differ in the last bits).
// scripts/cross_edge_test.sh builds the arm64 node (the cross-edge preset) and runs this test with
//   GRCONV_ARM64_EDGE=<build>/firmware-host/grconv-edge GRCONV_ARM64_QEMU=<build>/qemu-aarch64.sh
// Without them the test is skipped.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "common/dds_subscribers.hpp"
#include "edge_test_support.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

const char* env_or_null(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

class Arm64Edge : public ::testing::Test {
 protected:
  TempDir dir;
  std::string model = std::string(GRCONV_SOURCE_DIR) + "/models/default_int8.grcv";

  // Runs one edge node (argv0 = the program, or the qemu wrapper then the program) on the same synthetic
  // sample scenes (scenes/, seed 7), with an x86-64 grconv-echo subscribed first; returns the arrays received and the
  // node's log.
  std::vector<json> run_node(std::vector<std::string> command, const std::string& tag, std::string* log) {
    const std::string base = dir / tag;
    Process echo({program("grconv-echo"), "rt/grconv/grasps", "--count", "2", "--timeout", "600"}, base + "_echo.out",
                 base + "_echo.err");
    EXPECT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo.err();  // before the publisher
    // A slow camera (0.05 Hz) so that even an emulated core finishes each frame before the next: no drops.
    command.push_back("--source");
    command.push_back(std::string("cornell:") + GRCONV_SOURCE_DIR + "/scenes");
    for (const char* a : {"--frames", "2", "--rate", "0.05", "--grasps", "3", "--model"}) command.emplace_back(a);
    command.push_back(model);
    Process edge(command, base + ".out", base + ".err");
    const int code = edge.wait(600s);
    *log = edge.err();
    EXPECT_EQ(code, 0) << tag << ": " << *log;
    EXPECT_EQ(echo.wait(60s), 0) << tag << ": " << echo.err();
    return json_lines(echo.out());
  }
};

TEST_F(Arm64Edge, QemuNodePublishesToAnX86SubscriberTheGraspsTheX86NodeComputes) {
  const char* arm64_edge = env_or_null("GRCONV_ARM64_EDGE");
  const char* qemu = env_or_null("GRCONV_ARM64_QEMU");
  if (!arm64_edge || !qemu)
    GTEST_SKIP() << "GRCONV_ARM64_EDGE / GRCONV_ARM64_QEMU not set (scripts/cross_edge_test.sh)";
  ASSERT_TRUE(std::filesystem::exists(arm64_edge)) << arm64_edge;
  ASSERT_TRUE(std::filesystem::exists(model)) << model;
  dds_env();

  std::string arm_log, x86_log;
  const auto arm = run_node({qemu, arm64_edge}, "arm64", &arm_log);
  const auto x86 = run_node({program("grconv-edge")}, "x86", &x86_log);
  // The emulated core picks the aarch64 kernels (cortex-a76: dot product), not a scalar fallback.
  EXPECT_NE(arm_log.find("int8 neon"), std::string::npos) << arm_log;
  ASSERT_EQ(arm.size(), 2u) << arm_log;
  ASSERT_EQ(x86.size(), 2u) << x86_log;
  for (size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(arm[f]["source_frame"], x86[f]["source_frame"]);
    EXPECT_EQ(arm[f]["roi_x"], x86[f]["roi_x"]);
    EXPECT_EQ(arm[f]["roi_y"], x86[f]["roi_y"]);
    const json &a = arm[f]["grasps"], &b = x86[f]["grasps"];
    ASSERT_EQ(a.size(), b.size()) << "frame " << f;
    ASSERT_GT(a.size(), 0u) << "the default model finds grasps on the synthetic scenes";
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i]["u"], b[i]["u"]) << "frame " << f << " grasp " << i;
      EXPECT_EQ(a[i]["v"], b[i]["v"]) << "frame " << f << " grasp " << i;
      EXPECT_NEAR(a[i]["angle"].get<double>(), b[i]["angle"].get<double>(), 1e-4) << "frame " << f << " grasp " << i;
      EXPECT_NEAR(a[i]["width_px"].get<double>(), b[i]["width_px"].get<double>(), 1e-3) << "frame " << f;
      EXPECT_NEAR(a[i]["quality"].get<double>(), b[i]["quality"].get<double>(), 1e-4) << "frame " << f;
      EXPECT_NEAR(a[i]["z"].get<double>(), b[i]["z"].get<double>(), 1e-6) << "frame " << f;
    }
  }
}

}  // namespace
}  // namespace grconv::testing
