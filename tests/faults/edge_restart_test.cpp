// The edge node is killed mid-motion and restarted, with grconv-controller and grconv-sim-baxter running
// (real processes, loopback DDS). What must happen: the controller holds within the grasp watchdog period and
// sends no new motion while the node is gone; the restarted node (whose frame numbers start again at 0) is
// accepted as fresh input, and the controller resumes from the measured joints and finishes the motion.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "fault_support.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

TEST(EdgeRestart, ControllerHoldsWhileTheEdgeNodeIsDeadAndResumesWhenItIsBack) {
  dds_env();
  for (const char* p : {"grconv-edge", "grconv-controller", "grconv-sim-baxter"})
    ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
  TempDir dir;
  const std::string frames = dir / "frames", config = dir / "controller.json";
  std::filesystem::create_directories(frames);
  write_scene_frames(frames, 2, 400);
  const std::string model = write_random_model(dir / "random_c2.grcv", 2, 21);
  std::ofstream(config) << far_home_config();
  const double grasp_timeout_s = 0.5;  // the controller's default

  const dds::Participant participant;
  BusRecorder bus(participant);
  auto start = [&](const std::string& name, std::vector<std::string> args) {
    return start_program(dir, name, std::move(args));
  };
  const std::vector<std::string> edge_args = {"--source", "replay:" + frames, "--loop", "--model",
                                              model,      "--rate",           "10"};
  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller", {"--config", config, "--cycles", "1", "--timeout", "60"});
  auto edge = start("grconv-edge", edge_args);

  const double duration = wait_for_motion(*controller, "home", 60s);
  ASSERT_GT(duration, 1.0) << controller->err() << edge->err();
  const double t_start = bus.now();
  while (bus.now() < t_start + 0.3 * duration) std::this_thread::sleep_for(5ms);
  edge->signal(SIGKILL);
  edge->wait(5s);
  const double t_kill = bus.now();
  ASSERT_TRUE(eventually([&] { return log_has(*controller, "watchdog: grasps stale"); }, 3s)) << controller->err();
  std::this_thread::sleep_for(1500ms);  // without an edge node for a while: the arm must stay held all along
  const double t_restart = bus.now();
  const size_t log_at_restart = controller->err().size();

  // Held: the last command change within the watchdog period (+ a 10 ms command period and slack), then none.
  double last_change = t_kill;
  const auto before = bus.commands_between(t_kill - 1.0, t_restart);
  for (size_t k = 1; k < before.size(); ++k)
    if (max_abs_diff(before[k].q, before[k - 1].q) > 1e-9) last_change = before[k].t;
  std::printf("[ faults ] edge node killed mid-motion: commands frozen %.3f s later (watchdog %.2f s)\n",
              last_change - t_kill, grasp_timeout_s);
  EXPECT_LE(last_change - t_kill, grasp_timeout_s + 0.2);
  EXPECT_GT(bus.commands_between(last_change, t_restart).size(), 50u) << "the hold must be commanded";

  // Back: the restarted node's arrays are fresh input; the controller resumes and gets home.
  auto restarted = start("grconv-edge", edge_args);
  ASSERT_TRUE(
      eventually([&] { return log_has(*controller, "inputs fresh again; resuming home", log_at_restart); }, 30s))
      << controller->err() << restarted->err();
  ASSERT_TRUE(eventually([&] { return log_has(*controller, "at home: waiting for a grasp"); }, 30s))
      << controller->err();
  controller->signal(SIGTERM);
  ASSERT_EQ(controller->wait(10s), 0) << controller->err();
  const auto after = bus.commands_between(t_restart, bus.now());
  ASSERT_GT(after.size(), 20u);
  double worst_step = 0;
  for (size_t k = 1; k < after.size(); ++k) worst_step = std::max(worst_step, max_abs_diff(after[k].q, after[k - 1].q));
  EXPECT_LT(worst_step, 0.04) << "resuming must not jump";
  // Home was reached (the controller may start a pick on the random model's grasps right after it).
  double closest = 1e9;
  for (const auto& st : bus.states())
    if (st.t > t_restart) closest = std::min(closest, max_abs_diff(st.q, far_home()));
  EXPECT_LT(closest, 0.01) << "the resumed motion did not reach home";
  const std::string out = controller->out();
  const json summary = json::parse(out.substr(out.find_last_of('\n', out.size() - 2) + 1), nullptr, false);
  ASSERT_TRUE(summary.is_object()) << out;
  EXPECT_GE(summary["holds"].get<int>(), 1);
  EXPECT_EQ(summary["grasp_arrays_ignored"], 0) << "the restarted node's arrays must not look old";
  restarted->signal(SIGTERM);
  sim->signal(SIGTERM);
}

}  // namespace
}  // namespace grconv::testing
