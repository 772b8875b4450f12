// An edge host whose clock runs ahead of the controller's (libfaketime preloaded into the real grconv-edge, 0.8 s
// ahead: inside the 1 s future-stamp tolerance, so its arrays are used). Killed while the arm moves on its grasp,
// the controller holds within 1 s of the last array it received, because every age is measured from reception on
// the controller's own monotonic clock; on the sender's stamps it would hold only 0.5 + 0.8 s later.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <regex>
#include <thread>

#include "common/command_freeze.hpp"
#include "common/sanitizers.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"
#include "edge/edge_test_support.hpp"
#include "model/tools/synth/scene_generator.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

// Debian's faketime package (scripts/setup.sh), preloaded directly rather than through the `faketime` wrapper
// (which forks), so that SIGKILL reaches the edge node itself.
constexpr const char* kLibFaketime = "/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1";

// Sets `vars` in this process's environment for the life of the object (a child spawned meanwhile inherits them).
class ScopedEnv {
 public:
  explicit ScopedEnv(const std::vector<std::pair<std::string, std::string>>& vars) {
    for (const auto& [k, v] : vars) {
      const char* old = std::getenv(k.c_str());
      saved_.emplace_back(k, old ? std::optional<std::string>(old) : std::nullopt);
      ::setenv(k.c_str(), v.c_str(), 1);
    }
  }
  ~ScopedEnv() {
    for (const auto& [k, v] : saved_) {
      if (v) ::setenv(k.c_str(), v->c_str(), 1);
      else ::unsetenv(k.c_str());
    }
  }

 private:
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

TEST(EdgeClock, AnEdgeNodeWhoseClockRunsAheadIsHeldOnTheControllersClockWhenItDies) {
  if (kAddressSanitizer)
    GTEST_SKIP() << "libfaketime does not run inside an ASan-instrumented program (the release suite runs this)";
  dds_env();
  for (const char* p : {"grconv-edge", "grconv-controller", "grconv-sim-baxter"})
    ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
  ASSERT_TRUE(std::filesystem::exists(kLibFaketime)) << kLibFaketime << ": scripts/setup.sh installs faketime";
  TempDir dir;
  {
    const std::string frames = dir / "scene";
    std::filesystem::create_directories(frames);
    const synth::SceneGenerator generator(11);  // a scene whose best grasp the demo arm reaches
    RgbdFrame frame;
    generator.render(0, frame);
    write_frame(frames, "scene_", frame.rgb, frame.depth);
  }
  const dds::Participant participant;
  dds::Reader<msg::JointCommand> commands(participant, topics::kLeftJointCommand, topics::kCommandQos);
  dds::Reader<msg::GraspArray> arrays(participant, topics::kGrasps, topics::kGraspsQos);
  int n = 0;
  auto start = [&](const std::string& name, std::vector<std::string> args) {
    args.insert(args.begin(), program(name));
    const std::string base = dir / (name + "-" + std::to_string(n++));
    return std::make_unique<ChildProcess>(args, base + ".out", base + ".err");
  };
  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller", {"--cycles", "1", "--timeout", "150", "--grasp-timeout", "0.5"});
  std::unique_ptr<ChildProcess> edge;
  {
    // Only the wall clock is off, as on a host whose NTP is wrong (a monotonic clock is never compared across
    // hosts); libfaketime's faked monotonic clock also stalls the edge node's timed waits.
    std::vector<std::pair<std::string, std::string>> vars = {{"LD_PRELOAD", kLibFaketime},
                                                             {"FAKETIME", "+0.8"},
                                                             {"FAKETIME_DONT_FAKE_MONOTONIC", "1"}};
    const ScopedEnv env(vars);
    edge = start("grconv-edge", {"--source", "replay:" + (dir / "scene"), "--loop", "--rate", "10", "--threads", "1",
                                 "--grasps", "3", "--camera-id", "camA"});
  }
  msg::GraspArray a;
  ASSERT_TRUE(arrays.take(a, 60s)) << "no array from the edge node\n" << edge->err();
  const double ahead_s = static_cast<double>(a.header.stamp.to_ns() - dds::wall_time_ns()) * 1e-9;
  std::printf("[ edge clock ] the edge node's stamps are %.3f s ahead of this host's clock\n", ahead_s);
  ASSERT_GT(ahead_s, 0.6) << "libfaketime did not move the edge node's clock";
  ASSERT_LT(ahead_s, 1.0);

  // The pre-grasp motion's duration, from its log line, once it starts.
  const std::regex pregrasp(R"(pregrasp: \d+ waypoints, ([0-9.]+) s)");
  double duration = 0;
  ASSERT_TRUE(eventually(
      [&] {
        std::smatch m;
        const std::string err = controller->err();
        if (std::regex_search(err, m, pregrasp)) duration = std::stod(m[1]);
        return duration > 0 || !controller->running();
      },
      120s))
      << controller->err();
  ASSERT_GT(duration, 0.5) << controller->err();
  const CommandFreeze freeze = measure_command_freeze(commands, 0.4 * duration, 2.5, [&] { edge->signal(SIGKILL); });
  EXPECT_TRUE(freeze.moving_before_kill) << "the arm was not moving when the edge node died";
  std::printf("[ edge clock ] edge node 0.8 s ahead killed mid-motion: commands frozen %.3f s later (watchdog 0.5 s)\n",
              freeze.frozen_after_s);
  EXPECT_LE(freeze.frozen_after_s, 1.0);
  EXPECT_GT(freeze.last_command_after_s, 2.0) << "the controller must keep commanding the hold";
  EXPECT_NE(controller->err().find("watchdog: grasps stale"), std::string::npos) << controller->err();
  controller->signal(SIGTERM);
  EXPECT_EQ(controller->wait(10s), 0) << controller->err();
  sim->signal(SIGTERM);
  EXPECT_EQ(sim->wait(10s), 0) << sim->err();
}

}  // namespace
}  // namespace grconv::testing
