// Over real processes and a real ROS 1 master on 127.0.0.1 (Debian's roscore on a free port): the ROS 1
// simulated Baxter (grconv-sim-baxter --ros1), grconv-controller --joint-sink ros1 and the edge node with the
// default model on the bundled scene, as in `./run demo --robot ros1`. Debian's own rostopic, a client this
// project did not write, checks the topics' types and rates and sends the commands a test needs.
//  - pick-and-place completes, with the gripper id read from the gripper's state;
//  - an e-stop mid-motion: no command reaches the robot later than 0.5 s after it, the controller exits 3;
//  - joint states that stop: the controller's watchdog holds and the arm stays still;
//  - a master that goes away: the controller stops with a fault;
//  - a second publisher of the joint states (old or current stamps): a fault naming both nodes, and no command
//    strays from the robot's own joints;
//  - a master that stops answering (SIGSTOP): a fault within 2 s, and the controller exits at once; one
//    stopped by SIGTERM at that moment exits without waiting on the master either;
//  - a robot slow to enable: the first command is the pose measured once it is enabled;
//  - the simulated robot ignores commands while disabled and gripper commands with another id.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "common/eventually.hpp"
#include "common/json_lines.hpp"
#include "common/loopback_dds.hpp"
#include "common/program_test.hpp"
#include "drivers/clock/clock.hpp"
#include "ros1/ros_master.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

struct Sample {
  double t;
  std::vector<double> q;
  double gripper_target;
  bool enabled;
  std::vector<std::vector<double>> commands;  // the left limb's joint commands applied in this tick
};

// grconv-sim-baxter --record: one JSON line per tick.
std::vector<Sample> read_record(const std::string& path) {
  std::vector<Sample> out;
  for (const json& j : json_lines(ChildProcess::slurp(path)))
    out.push_back({j["t"].get<double>(), j["left"]["q"].get<std::vector<double>>(),
                   j["left"]["gripper_target"].get<double>(), j["enabled"].get<bool>(),
                   j["left"]["commands"].get<std::vector<std::vector<double>>>()});
  return out;
}

double max_joint_change(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// `rostopic echo -p` lines: "%time,field.mode,…" then one line per message, its arrival time (ns) first.
size_t command_lines(const std::string& text, int64_t* last_ns = nullptr) {
  size_t n = 0;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '%' || line.find(',') == std::string::npos) continue;
    if (last_ns) *last_ns = std::max<int64_t>(*last_ns, std::stoll(line.substr(0, line.find(','))));
    ++n;
  }
  return n;
}

class Ros1System : public RosMasterTest {
 protected:
  void SetUp() override {
    dds_env();  // the grasps still travel over DDS (edge → controller)
    for (const char* p : {"grconv-controller", "grconv-sim-baxter", "grconv-edge"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    if (!std::filesystem::exists("/usr/bin/rostopic"))
      GTEST_SKIP() << "Debian's python3-rostopic is not installed (scripts/setup.sh installs it)";
    RosMasterTest::SetUp();
  }

  std::unique_ptr<ChildProcess> start(const std::string& path, std::vector<std::string> args, const std::string& tag) {
    args.insert(args.begin(), path);
    return std::make_unique<ChildProcess>(args, dir / (tag + ".out"), dir / (tag + ".err"));
  }
  std::unique_ptr<ChildProcess> start_sim(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--ros1", "--record", dir / "sim.jsonl"};
    args.insert(args.end(), extra.begin(), extra.end());
    return start(program("grconv-sim-baxter"), args, "sim");
  }
  std::unique_ptr<ChildProcess> start_controller(std::vector<std::string> extra = {},
                                                 const std::string& timeout_s = "150") {
    std::vector<std::string> args = {"--joint-sink",    "ros1",
                                     "--cycles",        "1",
                                     "--timeout",       timeout_s,
                                     "--grasp-timeout", "30",
                                     "--scene-camera",  source_path("scenes/camera.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    return start(program("grconv-controller"), args, "controller");
  }
  std::unique_ptr<ChildProcess> start_edge() {
    return start(program("grconv-edge"),
                 {"--source", "cornell:" + source_path("scenes"), "--model", source_path("models/default_int8.grcv"),
                  "--rate", "2", "--frames", "1000"},
                 "edge");
  }
  std::unique_ptr<ChildProcess> rostopic(std::vector<std::string> args, const std::string& tag) {
    args.insert(args.begin(), {"-u", "/usr/bin/rostopic"});  // unbuffered: the tests read its output live
    return start("/usr/bin/python3", args, tag);             // Debian's Python, with the ROS modules
  }
  // Waits until `text` appears in the controller's log (or the controller exits).
  static bool wait_for_log(ChildProcess& p, const std::string& text, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (p.err().find(text) != std::string::npos) return true;
      if (!p.running()) return false;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  // Another node publishes the left arm's joints at another pose (s0 0.9 rad from the robot's), 100 Hz, beside
  // the robot (a `rosbag play` left running), with header stamps `stamp`: the controller uses none of them,
  // stops with a fault naming both nodes, and no command the robot received strays from its own joints.
  void expect_stray_joint_states_are_a_fault(const std::string& stamp, bool substitute) {
    auto sim = start_sim();
    auto controller = start_controller({}, "60");  // no grasps: it holds where the arm is
    ASSERT_TRUE(wait_for_log(*controller, "robot enabled", 60s)) << controller->err();
    std::vector<std::string> args = {"pub", "-r", "100"};
    if (substitute) args.push_back("-s");
    args.insert(args.end(), {"/robot/joint_states", "sensor_msgs/JointState",
                             "{header: {stamp: " + stamp +
                                 "}, name: [left_s0, left_s1, left_e0, left_e1, left_w0, left_w1, left_w2], "
                                 "position: [0.9, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]}"});
    auto stray = rostopic(args, "stray");
    const int code = controller->wait(60s);
    stray->signal(SIGINT);
    stray->wait(10s);
    sim->signal(SIGTERM);
    ASSERT_EQ(sim->wait(10s), 0) << sim->err();
    EXPECT_EQ(code, 3) << controller->err() << stray->err();
    const json summary = last_json_line(controller->out());
    ASSERT_FALSE(summary.is_discarded()) << controller->out();
    EXPECT_EQ(summary["result"], "fault");
    const std::string fault = summary["fault"].get<std::string>();
    EXPECT_NE(fault.find("two publishers of /robot/joint_states: /grconv_sim_baxter"), std::string::npos) << fault;
    EXPECT_NE(fault.find("and /rostopic_"), std::string::npos) << fault;
    EXPECT_GE(summary["joint_states_ignored"].get<uint64_t>(), 1u);

    const std::vector<Sample> rec = read_record(dir / "sim.jsonl");
    size_t commands = 0;
    double worst = 0;
    for (const Sample& s : rec)
      for (const std::vector<double>& c : s.commands) {
        ++commands;
        worst = std::max(worst, max_joint_change(c, s.q));
      }
    std::printf("[ ros1 ] %zu commands, at most %.2e rad from the robot's joints\n", commands, worst);
    EXPECT_GT(commands, 20u);
    EXPECT_LE(worst, 0.05);
  }
  // The last "average rate: X" rostopic hz printed.
  static double hz_of(const std::string& text) {
    static const std::regex re("average rate: ([0-9.]+)");
    double rate = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
      rate = std::stod((*it)[1]);
    return rate;
  }
};

TEST_F(Ros1System, PickAndPlaceCompletesWithTheGripperIdFromItsState) {
  auto sim = start_sim({"--gripper-id", "4242"});
  auto controller = start_controller();
  auto edge = start_edge();
  ASSERT_TRUE(wait_for_log(*controller, "pregrasp", 120s)) << controller->err();
  // While the arm moves: Debian's rostopic sees our types and rates.
  auto type_cmd = rostopic({"type", "/robot/limb/left/joint_command"}, "type_cmd");
  auto type_js = rostopic({"type", "/robot/joint_states"}, "type_js");
  auto hz_cmd = rostopic({"hz", "/robot/limb/left/joint_command"}, "hz_cmd");
  auto hz_js = rostopic({"hz", "/robot/joint_states"}, "hz_js");
  // rostopic hz reports once a second, over everything since it subscribed: a few reports of each, or fewer
  // when the task ends first (the commands stop: "no new messages").
  auto reported = [](const ChildProcess& p) {
    const std::string out = p.out();
    size_t n = 0;
    for (size_t at = out.find("average rate:"); at != std::string::npos; at = out.find("average rate:", at + 1)) ++n;
    return n >= 3 || (n >= 1 && out.find("no new messages") != std::string::npos);
  };
  EXPECT_TRUE(eventually([&] { return reported(*hz_cmd) && reported(*hz_js); }, 60s))
      << hz_cmd->out() << hz_cmd->err() << hz_js->out() << hz_js->err();
  hz_cmd->signal(SIGINT);
  hz_js->signal(SIGINT);
  EXPECT_EQ(type_cmd->wait(30s), 0) << type_cmd->err();
  EXPECT_EQ(type_js->wait(30s), 0) << type_js->err();
  hz_cmd->wait(10s);
  hz_js->wait(10s);
  EXPECT_EQ(type_cmd->out(), "baxter_core_msgs/JointCommand\n");
  EXPECT_EQ(type_js->out(), "sensor_msgs/JointState\n");
  std::printf("[ ros1 ] rostopic hz: joint_command %.1f Hz, joint_states %.1f Hz\n", hz_of(hz_cmd->out()),
              hz_of(hz_js->out()));
  EXPECT_GE(hz_of(hz_cmd->out()), 50.0) << hz_cmd->out() << hz_cmd->err();
  EXPECT_GE(hz_of(hz_js->out()), 50.0) << hz_js->out() << hz_js->err();

  const int code = controller->wait(150s);
  edge->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  ASSERT_EQ(code, 0) << controller->err();
  const json summary = last_json_line(controller->out());
  ASSERT_FALSE(summary.is_discarded()) << controller->out();
  EXPECT_EQ(summary["result"], "done") << controller->err();
  EXPECT_EQ(summary["joint_sink"], "ros1");
  EXPECT_LE(summary["grasp_error_mm"].get<double>(), 5.0);
  // The gripper id came from the state, the uncalibrated gripper was calibrated, and every gripper command
  // carried the right id: the gripper closed on the grasp and opened again.
  const std::string log = controller->err();
  EXPECT_NE(log.find("gripper id 4242"), std::string::npos) << log;
  EXPECT_NE(log.find("sent calibrate"), std::string::npos) << log;
  EXPECT_NE(sim->err().find(", 0 gripper commands with a wrong id"), std::string::npos) << sim->err();
  const std::vector<Sample> rec = read_record(dir / "sim.jsonl");
  auto closed = std::find_if(rec.begin(), rec.end(), [](const Sample& s) { return s.gripper_target == 0.0; });
  ASSERT_NE(closed, rec.end()) << "the gripper never closed";
  EXPECT_NE(std::find_if(closed, rec.end(), [](const Sample& s) { return s.gripper_target == 100.0; }), rec.end());
  for (const char* s :
       {"robot enabled", "descend:", "close gripper", "lift:", "place:", "open gripper", "pick-and-place 1 done"})
    EXPECT_NE(log.find(s), std::string::npos) << s << "\n" << log;
}

TEST_F(Ros1System, EstopMidMotionStopsTheCommandsAndTheControllerExitsNonZero) {
  auto sim = start_sim();
  auto controller = start_controller();
  auto edge = start_edge();
  // Every command that reaches the robot's topic, with the time it arrived.
  auto echo = rostopic({"echo", "-p", "/robot/limb/left/joint_command"}, "echo");
  ASSERT_TRUE(wait_for_log(*controller, "pregrasp", 120s)) << controller->err();
  // Python takes its time to start on a loaded machine: press the button once rostopic sees the stream.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (command_lines(echo->out()) < 100 && std::chrono::steady_clock::now() < deadline && controller->running())
    std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(controller->running()) << controller->err();
  ASSERT_EQ(controller->err().find("pick-and-place 1 done"), std::string::npos) << "finished before the e-stop";
  const int64_t estop_ns = clock::wall_ns();
  sim->signal(SIGUSR1);  // the red button
  const int code = controller->wait(10s);
  std::this_thread::sleep_for(1500ms);  // anything still on its way arrives now
  echo->signal(SIGINT);
  echo->wait(10s);
  edge->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  EXPECT_EQ(code, 3) << controller->err();
  const json summary = last_json_line(controller->out());
  EXPECT_EQ(summary["result"], "fault");
  EXPECT_NE(summary["fault"].get<std::string>().find("e-stopped"), std::string::npos) << summary.dump();

  int64_t last_ns = 0;
  const size_t commands = command_lines(echo->out(), &last_ns);
  ASSERT_GT(commands, 50u) << "rostopic echo saw too few commands:\n" << echo->err();
  const double after_s = static_cast<double>(last_ns - estop_ns) * 1e-9;
  std::printf("[ ros1 ] %zu commands seen; the last %.3f s after the e-stop\n", commands, after_s);
  EXPECT_LE(after_s, 0.5);
  // The arm was moving when the button was pressed, and the robot stayed stopped.
  const std::vector<Sample> rec = read_record(dir / "sim.jsonl");
  ASSERT_GT(rec.size(), 10u);
  EXPECT_FALSE(rec.back().enabled);
  EXPECT_NE(controller->err().find("joint sink fault, stopping: the robot is e-stopped"), std::string::npos)
      << controller->err();
}

TEST_F(Ros1System, JointStatesThatStopMakeTheArmHold) {
  auto sim = start_sim();
  auto controller = start_controller();
  auto edge = start_edge();
  ASSERT_TRUE(wait_for_log(*controller, "pregrasp", 120s)) << controller->err();
  std::this_thread::sleep_for(300ms);  // mid-motion
  sim->signal(SIGUSR2);                // the robot's joint states stop
  ASSERT_TRUE(wait_for_log(*controller, "joint states stale", 10s)) << controller->err();
  std::this_thread::sleep_for(2500ms);  // stopped for a while: the arm must hold all along (the last 1.5 s checked)
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  controller->signal(SIGTERM);
  controller->wait(10s);
  edge->signal(SIGTERM);
  ASSERT_NE(sim->err().find("joint states paused"), std::string::npos) << sim->err();
  // From 0.5 s after the watchdog fired to the end, the arm did not move.
  const std::vector<Sample> rec = read_record(dir / "sim.jsonl");
  ASSERT_GT(rec.size(), 200u);
  const double end = rec.back().t;
  auto from = std::find_if(rec.begin(), rec.end(), [&](const Sample& s) { return s.t >= end - 1.5; });
  ASSERT_NE(from, rec.end());
  double moved = 0;
  for (auto it = from; it != rec.end(); ++it) moved = std::max(moved, max_joint_change(from->q, it->q));
  std::printf("[ ros1 ] arm motion over the last 1.5 s with joint states stopped: %.2e rad\n", moved);
  EXPECT_LT(moved, 1e-3);
}

TEST_F(Ros1System, ALostMasterStopsTheController) {
  auto sim = start_sim();
  auto controller = start_controller();  // no grasps: it waits, streaming hold commands
  ASSERT_TRUE(wait_for_log(*controller, "robot enabled", 60s)) << controller->err();
  master.reset();  // roscore and its children gone; the nodes' own connections would carry on without it
  const int code = controller->wait(10s);
  sim->signal(SIGTERM);
  sim->wait(10s);
  EXPECT_EQ(code, 3) << controller->err();
  const json summary = last_json_line(controller->out());
  EXPECT_EQ(summary["result"], "fault");
  EXPECT_NE(summary["fault"].get<std::string>().find("lost the ROS master"), std::string::npos) << summary.dump();
}

TEST_F(Ros1System, AStrayJointStatePublisherWithOldStampsIsAFaultAndNeverMovesTheArm) {
  expect_stray_joint_states_are_a_fault("{secs: 1000, nsecs: 0}", /*substitute=*/false);
}

TEST_F(Ros1System, AStrayJointStatePublisherWithCurrentStampsIsAFaultAndNeverMovesTheArm) {
  expect_stray_joint_states_are_a_fault("now", /*substitute=*/true);  // rostopic -s: now = the current time
}

TEST_F(Ros1System, AStoppedMasterIsAFaultWithinTwoSecondsAndTheControllerExits) {
  auto sim = start_sim();
  auto controller = start_controller({}, "20");  // no grasps: it waits, streaming hold commands
  ASSERT_TRUE(wait_for_log(*controller, "robot enabled", 60s)) << controller->err();
  const auto stopped_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(master->stop()) << "no rosmaster under roscore";  // it holds its port and answers nothing
  const int code = controller->wait(15s);
  const double exit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped_at).count();
  master->resume();  // the simulated robot unregisters from it on exit
  sim->signal(SIGTERM);
  sim->wait(10s);
  std::printf("[ ros1 ] the controller exited %.2f s after the master stopped\n", exit_s);
  EXPECT_EQ(code, 3) << controller->err();
  // A fault within 2 s (a probe every 0.25 s, 1 s to answer) and an exit that waits on no master call; the
  // margin is the busy machine's.
  EXPECT_LE(exit_s, 3.0) << controller->err();
  const json summary = last_json_line(controller->out());
  EXPECT_EQ(summary["result"], "fault");
  EXPECT_NE(summary["fault"].get<std::string>().find("lost the ROS master"), std::string::npos) << summary.dump();
  EXPECT_NE(summary["fault"].get<std::string>().find("no answer within the deadline"), std::string::npos)
      << summary.dump();
}

TEST_F(Ros1System, AControllerStoppedWhileTheMasterIsStoppedExitsWithoutWaitingOnIt) {
  auto sim = start_sim();
  auto controller = start_controller({}, "20");
  ASSERT_TRUE(wait_for_log(*controller, "robot enabled", 60s)) << controller->err();
  const auto stopped_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(master->stop()) << "no rosmaster under roscore";
  controller->signal(SIGTERM);  // before the liveness check can have noticed
  const int code = controller->wait(15s);
  const double exit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped_at).count();
  master->resume();
  sim->signal(SIGTERM);
  sim->wait(10s);
  std::printf("[ ros1 ] stopped by SIGTERM, the controller exited %.2f s after the master stopped\n", exit_s);
  EXPECT_TRUE(code == 0 || code == 3) << code << "\n" << controller->err();  // stopped, or the fault came first
  EXPECT_LE(exit_s, 3.0) << controller->err();
}

TEST_F(Ros1System, ASlowEnableStartsTheTrajectoryFromThePoseMeasuredOnceEnabled) {
  // Grasps already flowing, and a home away from where the arm stands: the controller would start homing at
  // once, so a trajectory clock that ran while the robot enabled would send a sample far along it.
  auto edge = start_edge();
  auto echo = start(program("grconv-echo"), {"rt/grconv/grasps", "--count", "1", "--timeout", "120"}, "echo");
  ASSERT_EQ(echo->wait(130s), 0) << echo->err() << edge->err();
  const std::string config = dir / "config.json";
  std::ofstream(config) << R"({"home_rad": [0.3, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]})";
  auto sim = start_sim({"--enable-delay", "2"});
  auto controller = start_controller({"--config", config});
  ASSERT_TRUE(wait_for_log(*controller, "robot enabled", 60s)) << controller->err();
  ASSERT_TRUE(wait_for_log(*controller, "home:", 30s)) << controller->err();
  std::this_thread::sleep_for(1s);  // the homing under way
  controller->signal(SIGTERM);
  controller->wait(10s);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  edge->signal(SIGTERM);
  ASSERT_NE(sim->err().find("enable requested: enabled in 2"), std::string::npos) << sim->err();

  const std::vector<Sample> rec = read_record(dir / "sim.jsonl");
  auto first = std::find_if(rec.begin(), rec.end(), [](const Sample& s) { return !s.commands.empty(); });
  ASSERT_NE(first, rec.end()) << "no command reached the robot";
  ASSERT_NE(first, rec.begin());
  const std::vector<double>& measured = std::prev(first)->q;  // where the arm stood when the command came
  const double step = max_joint_change(first->commands.front(), measured);
  std::printf("[ ros1 ] first command %.2e rad from the measured pose, %.2f s after the robot's start\n", step,
              first->t);
  EXPECT_LE(step, 1e-6);
  EXPECT_TRUE(std::prev(first)->enabled);
  EXPECT_GE(first->t, 2.0);  // it came after the enabling, which took 2 s
  // And then the arm went home along the trajectory.
  double moved = 0;
  for (auto it = first; it != rec.end(); ++it) moved = std::max(moved, max_joint_change(it->q, measured));
  EXPECT_GT(moved, 0.05) << "the homing did not start";
}

TEST_F(Ros1System, SimulatedRobotIgnoresCommandsWhileDisabledAndWrongGripperIds) {
  auto sim = start_sim({"--gripper-id", "77", "--duration", "60"});
  auto pub = [&](const std::string& topic, const std::string& type, const std::string& yaml, const std::string& tag) {
    auto p = rostopic({"pub", "-1", topic, type, yaml}, tag);
    EXPECT_EQ(p->wait(60s), 0) << p->err();
  };
  // Disabled: a joint command is ignored.
  pub("/robot/limb/left/joint_command", "baxter_core_msgs/JointCommand", "{mode: 1, command: [0.3], names: [left_s0]}",
      "pub1");
  // A gripper command with another id than the state's is ignored, whatever it says.
  pub("/robot/end_effector/left_gripper/command", "baxter_core_msgs/EndEffectorCommand", "{id: 5, command: calibrate}",
      "pub2");
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  const std::string err = sim->err();
  EXPECT_NE(err.find("ignored a gripper command with id 5 (this gripper is 77)"), std::string::npos) << err;
  EXPECT_NE(err.find("0 joint commands applied, 1 ignored while disabled"), std::string::npos) << err;
}

}  // namespace
}  // namespace grconv::testing
