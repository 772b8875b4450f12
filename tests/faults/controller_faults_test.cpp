// Faults around the controller, over real processes (grconv-sim-baxter, grconv-controller) on loopback DDS;
// the grasp input comes from this process. What must happen:
//  - the controller is killed mid-motion: the simulated arm holds where the last command left it; a new
//    controller starts from the measured joints (no jump, no step faster than the speed limits) and finishes;
//  - the joint states stop mid-motion: the controller freezes its command within the joint-state watchdog
//    period, sends no new motion while they are missing, and resumes from the measured joints afterwards;
//  - duplicated and out-of-order grasp arrays from the feed's own writer are ignored and counted, and arrays of the
//    same camera from a second live writer are refused and counted; the motion is the same as without them;
//  - a second live writer of joint states (old stamps, or current ones) at another pose: the controller never
//    commands towards it, faults naming the writer and exits non-zero.
// (Grasp publisher death: ControllerEndToEnd.HoldsPositionWhenTheGraspPublisherDies; the edge node killed and
// restarted: edge_restart_test.cpp.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "fault_support.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

class ControllerFaults : public ProgramTest {
 protected:
  std::unique_ptr<dds::Participant> participant;
  std::string config = dir / "controller.json";

  void SetUp() override {
    dds_env();
    for (const char* p : {"grconv-controller", "grconv-sim-baxter"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    participant = std::make_unique<dds::Participant>();
    std::ofstream(config) << far_home_config();
  }
  std::unique_ptr<Process> controller() {
    return start("grconv-controller", {"--config", config, "--cycles", "1", "--timeout", "60"});
  }
  // Stops a controller that is waiting for a grasp (nothing to pick in an empty feed) and returns its summary.
  static json stop_at_home(Process& c) {
    EXPECT_TRUE(eventually([&] { return log_has(c, "at home: waiting for a grasp"); }, 30s)) << c.err();
    c.signal(SIGTERM);
    EXPECT_EQ(c.wait(10s), 0) << c.err();
    return last_json_line(c.out());
  }
};

TEST_F(ControllerFaults, ControllerKilledMidMotionArmHoldsAndANewControllerResumesWithoutAJump) {
  BusRecorder bus(*participant);
  GraspFeed feed(*participant, 30.0);
  auto sim = start("grconv-sim-baxter", {});
  auto first = controller();
  const double duration = wait_for_motion(*first, "home", 30s);
  ASSERT_GT(duration, 1.0) << first->err();
  const double t_start = bus.now();
  while (bus.now() < t_start + 0.4 * duration) std::this_thread::sleep_for(5ms);
  const kin::JointVector before_kill = bus.measured();
  ASSERT_GT(max_abs_diff(before_kill, kin::baxter_neutral()), 0.02) << "the arm had not started moving";
  first->signal(SIGKILL);
  first->wait(5s);
  const double t_kill = bus.now();

  // No controller: the simulator keeps the last command; after the joint lag the arm is still (and stays so).
  std::this_thread::sleep_for(1500ms);
  const kin::JointVector settled = bus.measured();
  std::this_thread::sleep_for(500ms);
  EXPECT_LT(max_abs_diff(bus.measured(), settled), 1e-4) << "the arm drifted without a controller";
  EXPECT_LT(max_abs_diff(settled, before_kill), 0.1) << "the arm moved far after its controller died";
  EXPECT_TRUE(bus.commands_between(t_kill + 0.05, bus.now()).empty());

  // A new controller starts from where the arm is, at the speed limits, and gets home.
  const double t_second = bus.now();
  auto second = controller();
  const json summary = stop_at_home(*second);
  const auto cmds = bus.commands_between(t_second, bus.now());
  ASSERT_GT(cmds.size(), 50u);
  EXPECT_LT(max_abs_diff(cmds.front().q, settled), 2e-3) << "the first command must be the measured position";
  double worst_step = 0;
  for (size_t k = 1; k < cmds.size(); ++k) worst_step = std::max(worst_step, max_abs_diff(cmds[k].q, cmds[k - 1].q));
  // Baxter's fastest joint is 4 rad/s; at 100 Hz and speed_scale 0.15 a step is far below 0.04 rad.
  EXPECT_LT(worst_step, 0.04) << "a command step faster than the speed limits";
  EXPECT_LT(max_abs_diff(bus.measured(), far_home()), 0.01) << "the new controller did not finish the motion";
  EXPECT_EQ(summary["stage"], "wait_for_grasp") << second->err();
  sim->signal(SIGTERM);
}

TEST_F(ControllerFaults, JointStatesStopMidMotionCommandsFreezeAndResumeFromTheMeasuredJoints) {
  BusRecorder bus(*participant);
  GraspFeed feed(*participant, 30.0);
  auto sim = start("grconv-sim-baxter", {});
  auto c = controller();
  const double duration = wait_for_motion(*c, "home", 30s);
  ASSERT_GT(duration, 1.0) << c->err();
  const double t_start = bus.now();
  while (bus.now() < t_start + 0.4 * duration) std::this_thread::sleep_for(5ms);
  sim->signal(SIGSTOP);  // the simulator freezes: no joint states (and the arm does not move)
  const double t_stop = bus.now();
  std::this_thread::sleep_for(1500ms);  // frozen well past the joint-state watchdog (0.2 s)
  const double t_cont = bus.now();
  const size_t log_at_cont = c->err().size();
  sim->signal(SIGCONT);

  ASSERT_TRUE(eventually([&] { return log_has(*c, "watchdog: joint states stale"); }, 1s)) << c->err();
  // Frozen within the watchdog period (0.2 s) plus a command period and scheduling slack …
  const auto during = bus.commands_between(t_stop + 0.2 + 0.15, t_cont);
  ASSERT_GT(during.size(), 50u) << "the controller must keep commanding the hold";
  for (const auto& s : during)
    EXPECT_LT(max_abs_diff(s.q, during.front().q), 1e-9) << "a new command at t = " << s.t << " with stale joints";
  const double t_last_change = [&] {
    double t = t_stop;
    const auto all = bus.commands_between(t_stop - 1.0, t_cont);
    for (size_t k = 1; k < all.size(); ++k)
      if (max_abs_diff(all[k].q, all[k - 1].q) > 1e-9) t = all[k].t;
    return t;
  }();
  std::printf("[ faults ] joint states stopped: commands frozen %.3f s later (watchdog 0.2 s)\n",
              t_last_change - t_stop);
  EXPECT_LE(t_last_change - t_stop, 0.2 + 0.15);

  // … then resumes from the measured joints (the arm did not move while frozen) and finishes.
  const json summary = stop_at_home(*c);
  EXPECT_TRUE(log_has(*c, "inputs fresh again; resuming home", log_at_cont)) << c->err();
  const auto after = bus.commands_between(t_cont, bus.now());
  ASSERT_GT(after.size(), 50u);
  double worst_step = 0;
  for (size_t k = 1; k < after.size(); ++k) worst_step = std::max(worst_step, max_abs_diff(after[k].q, after[k - 1].q));
  EXPECT_LT(worst_step, 0.04) << "resuming must not jump";
  EXPECT_LT(max_abs_diff(bus.measured(), far_home()), 0.01);
  EXPECT_GE(summary["holds"].get<int>(), 1);
  sim->signal(SIGTERM);
}

TEST_F(ControllerFaults, DuplicateAndOutOfOrderSamplesAreIgnored) {
  BusRecorder bus(*participant);
  GraspFeed feed(*participant, 30.0);
  auto sim = start("grconv-sim-baxter", {});
  auto c = controller();
  ASSERT_GT(wait_for_motion(*c, "home", 30s), 1.0) << c->err();

  // The feed's own writer repeats its newest array and replays arrays captured 5 s ago; a second writer of the
  // same camera sends copies of the newest.
  dds::Writer<msg::GraspArray> second(*participant, topics::kGrasps, topics::kGraspsQos);
  uint64_t replayed = 0;
  // (Keep-last 1: each is given a few control periods to be taken before the next overwrites it.)
  while (!log_has(*c, "at home: waiting for a grasp") && c->running()) {
    msg::GraspArray dup = feed.last();
    msg::GraspArray old = dup;
    old.header.stamp = msg::Time::from_ns(old.header.stamp.to_ns() - 5'000'000'000);
    old.frame_number += 1000;
    feed.replay(dup);
    std::this_thread::sleep_for(7ms);
    feed.replay(old);
    std::this_thread::sleep_for(7ms);
    second.write(dup);
    std::this_thread::sleep_for(7ms);
    replayed += 3;
    if (bus.now() > 40) break;
  }
  const json summary = stop_at_home(*c);
  ASSERT_TRUE(summary.is_object()) << c->out();
  std::printf(
      "[ faults ] %llu replayed samples; controller ignored %llu grasp arrays, refused %llu of a second writer\n",
      (unsigned long long)replayed, (unsigned long long)summary["grasp_arrays_ignored"].get<uint64_t>(),
      (unsigned long long)summary["grasp_arrays_other_writer"].get<uint64_t>());
  EXPECT_GT(summary["grasp_arrays_ignored"].get<uint64_t>(), 10u);
  EXPECT_GT(summary["grasp_arrays_other_writer"].get<uint64_t>(), 10u);
  EXPECT_LE(summary["grasp_arrays"].get<uint64_t>(), feed.published()) << "a replayed array was used";
  EXPECT_TRUE(log_has(*c, "ignoring grasp arrays of camera 'feed' from a second live writer")) << c->err();
  EXPECT_EQ(summary["result"], "stopped") << c->err();
  EXPECT_EQ(c->err().find("FAULT"), std::string::npos) << c->err();
  EXPECT_LT(max_abs_diff(bus.measured(), far_home()), 0.01);
  sim->signal(SIGTERM);
}

// A second publisher of /robot/joint_states (a bag left playing, a second simulator) at another pose, 100 Hz for
// 3 s, while the controller waits for a grasp at home. Whatever its stamps, no command goes towards its pose
// (every one stays within 0.05 rad of the robot's own joints) and the run ends with the fault naming the writer.
class StrayJointStates : public ControllerFaults, public ::testing::WithParamInterface<bool> {};

TEST_P(StrayJointStates, ASecondLiveWriterIsAFaultAndNothingMovesTowardsIt) {
  const bool current_stamps = GetParam();
  BusRecorder bus(*participant);
  GraspFeed feed(*participant, 30.0);
  auto sim = start("grconv-sim-baxter", {});
  auto c = start("grconv-controller", {"--cycles", "1", "--timeout", "30"});  // home: where the simulator starts
  ASSERT_TRUE(eventually([&] { return log_has(*c, "at home: waiting for a grasp"); }, 30s)) << c->err();
  ASSERT_TRUE(eventually([&] { return !bus.states().empty(); }, 10s)) << "no joint state from the simulator";
  const kin::JointVector robot = bus.measured();
  const double t_stray = bus.now();
  dds::Writer<msg::JointState> stray(*participant, topics::kJointStates, topics::kStateQos);
  msg::JointState js = bus.last_state();
  ASSERT_FALSE(js.name.empty());
  for (size_t k = 0; k < js.name.size(); ++k)
    if (js.name[k] == "left_s0") js.position[k] += 0.9;
  int sent = 0;
  while (bus.now() < t_stray + 3.0 && c->running()) {
    const int64_t now = dds::wall_time_ns();
    js.header.stamp = msg::Time::from_ns(current_stamps ? now : now - 5'000'000'000);
    stray.write(js);
    ++sent;
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(sent, 0);
  EXPECT_EQ(c->wait(10s), 3) << "a fault's exit status" << c->err();
  const json summary = last_json_line(c->out());
  ASSERT_TRUE(summary.is_object()) << c->out();
  EXPECT_EQ(summary["result"], "fault");
  const std::string fault = summary["fault"].get<std::string>();
  std::printf("[ faults ] stray joint states (%s stamps): %s\n", current_stamps ? "current" : "old", fault.c_str());
  EXPECT_NE(fault.find("joint states from a second live writer"), std::string::npos) << fault;
  EXPECT_NE(fault.find("handle 0x"), std::string::npos) << fault;
  EXPECT_GE(summary["joint_states_ignored"].get<uint64_t>(), 1u);
  double worst = 0;
  for (const auto& cmd : bus.commands_between(t_stray, bus.now())) worst = std::max(worst, max_abs_diff(cmd.q, robot));
  for (const auto& st : bus.states()) {
    if (st.t <= t_stray) continue;
    EXPECT_LT(max_abs_diff(st.q, robot), 0.05) << "the arm moved at t = " << st.t;
  }
  std::printf("[ faults ] largest command deviation from the robot's joints: %.4f rad\n", worst);
  EXPECT_LT(worst, 0.05);
  sim->signal(SIGTERM);
}

INSTANTIATE_TEST_SUITE_P(Stamps, StrayJointStates, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Current" : "Old"; });

}  // namespace
}  // namespace grconv::testing
