// Acceptance, over real DDS processes on the loopback configuration: a grasp publisher (grasps computed
// from a rendered synthetic RGB-D frame), grconv-controller and grconv-sim-baxter.
//  - the simulated gripper reaches the grasp pose computed from the frame within 5 mm and 3°, and the
//    pick-and-place completes (the gripper opens over the place position, the arm returns home);
//  - killing the grasp publisher mid-motion makes the controller hold position within the watchdog period;
//    restarted, the controller resumes and completes;
//  - the watchdog runs on the controller's clock: a publisher whose clock is ahead (libfaketime) still gets the arm
//    held within 1 s of its death, and one far ahead is refused and counted;
//  - two cameras on one topic: only the calibrated camera's arrays are planned from, the other is counted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <regex>

#include "calib/camera.hpp"
#include "calib/frames.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/task/pick_place_config.hpp"
#include "common/eventually.hpp"
#include "common/json_lines.hpp"
#include "common/loopback_dds.hpp"
#include "common/program_test.hpp"
#include "common/command_freeze.hpp"
#include "common/sanitizers.hpp"
#include "calib/calib_file.hpp"
#include "drivers/camera/intrinsics_lookup.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "geometry_msgs.h"
#include "tf2_msgs.h"
#include "model/tools/synth/scene_generator.hpp"

#include <opencv2/imgcodecs.hpp>

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

struct FrameGrasp {
  json message;                                // what the publisher sends
  std::vector<Eigen::Vector3d> camera_points;  // per grasp, from the depth frame
  std::vector<double> angles;
};

// Renders synthetic scene `index` and turns its ground-truth grasps into camera-frame grasps the way the
// edge node does: the depth image at the grasp centre, deprojected with the camera's intrinsics.
FrameGrasp grasps_from_frame(uint64_t seed, int index) {
  const synth::SceneGenerator gen(seed);
  const synth::SyntheticScene scene = gen.scene(index);
  cv::Mat rgb, depth;
  gen.render(scene, rgb, depth);
  const synth::SceneCamera& cam = gen.config().camera;
  const calib::CameraIntrinsics k = camera::scene_camera_intrinsics(cam);
  FrameGrasp out;
  out.message = {
      {"rate_hz", 30.0}, {"image_width", cam.width}, {"image_height", cam.height}, {"grasps", json::array()}};
  for (const synth::SceneGrasp& g : scene.grasps) {
    const int u = static_cast<int>(std::lround(g.u)), v = static_cast<int>(std::lround(g.v));
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
    const float z = depth.at<float>(v, u);
    if (!(z > 0.0f) || !std::isfinite(z)) continue;  // missing depth: the edge would mark it invalid
    const Eigen::Vector3d p = calib::deproject(k, g.u, g.v, z);
    out.camera_points.push_back(p);
    out.angles.push_back(g.angle);
    out.message["grasps"].push_back({{"u", g.u},
                                     {"v", g.v},
                                     {"angle", g.angle},
                                     {"width_px", g.length},
                                     {"quality", 0.9 - 0.1 * static_cast<double>(out.angles.size())},
                                     {"x", p.x()},
                                     {"y", p.y()},
                                     {"z", p.z()},
                                     {"width_m", g.length * z / cam.fx}});
    if (out.angles.size() == 3) break;
  }
  return out;
}

struct Tick {
  double t;
  Eigen::Isometry3d tcp;
  kin::JointVector q, qd;
  double gripper_target;
};

// grconv-sim-baxter --record: one JSON line per tick.
std::vector<Tick> read_record(const std::string& path) {
  std::vector<Tick> ticks;
  for (const json& j : json_lines(ChildProcess::slurp(path))) {
    const json& l = j["left"];
    Tick t;
    t.t = j["t"].get<double>();
    const auto p = l["tcp"].get<std::vector<double>>();
    t.tcp = Eigen::Isometry3d::Identity();
    t.tcp.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    t.tcp.linear() = Eigen::Quaterniond(p[6], p[3], p[4], p[5]).toRotationMatrix();
    const auto q = l["q"].get<std::vector<double>>(), qd = l["qd"].get<std::vector<double>>();
    for (int i = 0; i < kin::kArmDof; ++i) {
      t.q[i] = q[static_cast<size_t>(i)];
      t.qd[i] = qd[static_cast<size_t>(i)];
    }
    t.gripper_target = l["gripper_target"].get<double>();
    ticks.push_back(t);
  }
  return ticks;
}

class ControllerEndToEnd : public ProgramTest {
 protected:
  task::PickPlaceConfig config;  // the controller's defaults: the demo scene
  FrameGrasp frame;

  void SetUp() override {
    dds_env();
    for (const char* p : {"grconv-controller", "grconv-sim-baxter"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    frame = grasps_from_frame(7, 0);
    ASSERT_FALSE(frame.angles.empty()) << "the synthetic scene has no grasp with valid depth";
    std::ofstream(dir / "grasps.json") << frame.message.dump();
  }

  // The grasp publisher process on `grasps` (a file in dir); with `clock_offset` (libfaketime's FAKETIME, e.g.
  // "+0.8") its every clock runs that far off ours.
  std::unique_ptr<ChildProcess> start_publisher(const std::string& grasps = "grasps.json",
                                                const std::string& clock_offset = {}) {
    static int n = 0;
    const std::string base = dir / ("publisher" + std::to_string(n++));
    std::vector<std::pair<std::string, std::string>> env = {{"GRCONV_TEST_GRASP_PUBLISHER", dir / grasps}};
    if (!clock_offset.empty()) {
      EXPECT_TRUE(std::filesystem::exists(kLibFaketime)) << kLibFaketime << ": scripts/setup.sh installs faketime";
      env.emplace_back("LD_PRELOAD", kLibFaketime);
      env.emplace_back("FAKETIME", clock_offset);
      if (kAddressSanitizer) env.emplace_back("ASAN_OPTIONS", "detect_leaks=0:verify_asan_link_order=0");
    }
    std::vector<std::pair<std::string, std::optional<std::string>>> saved;
    for (const auto& [k, v] : env) {
      const char* old = std::getenv(k.c_str());
      saved.emplace_back(k, old ? std::optional<std::string>(old) : std::nullopt);
      ::setenv(k.c_str(), v.c_str(), 1);
    }
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    auto p = std::make_unique<ChildProcess>(std::vector<std::string>{self}, base + ".out", base + ".err");
    for (const auto& [k, v] : saved) {
      if (v) ::setenv(k.c_str(), v->c_str(), 1);
      else ::unsetenv(k.c_str());
    }
    return p;
  }
  // Debian's faketime package (scripts/setup.sh); preloaded directly rather than through the `faketime` wrapper,
  // which forks, so that a signal to the child reaches the publisher itself.
  static constexpr const char* kLibFaketime = "/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1";

  // The pose the controller must reach for grasp i: computed here from the frame's camera point.
  Eigen::Vector3d expected_position(int i) const {
    Eigen::Vector3d p = config.base_T_camera * frame.camera_points[static_cast<size_t>(i)];
    p.z() = std::max(p.z() - config.grasp_depth_m, config.table_z_m + config.table_clearance_m);
    return p;
  }
  double expected_yaw(int i) const {
    return calib::closing_axis_yaw(config.base_T_camera, frame.camera_points[static_cast<size_t>(i)],
                                   frame.angles[static_cast<size_t>(i)]);
  }
};

TEST_F(ControllerEndToEnd, ReachesTheGraspFromTheFrameAndCompletesPickAndPlace) {
  auto sim = start("grconv-sim-baxter", {"--record", dir / "sim.jsonl"});
  auto controller = start("grconv-controller", {"--cycles", "1", "--timeout", "90", "--plot", dir / "joints.png"});
  auto publisher = start_publisher();
  const int code = controller->wait(100s);
  publisher->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  ASSERT_EQ(code, 0) << controller->err();
  const json summary = last_json_line(controller->out());
  ASSERT_FALSE(summary.is_discarded()) << controller->out();
  EXPECT_EQ(summary["result"], "done") << controller->err();
  EXPECT_EQ(summary["cycles"], 1);
  const int index = summary["grasp_index"].get<int>();
  ASSERT_GE(index, 0);
  ASSERT_LT(index, static_cast<int>(frame.angles.size()));

  const std::vector<Tick> ticks = read_record(dir / "sim.jsonl");
  ASSERT_GT(ticks.size(), 100u);
  // The simulated gripper when the close command arrived: at the grasp pose from the frame.
  size_t close = 0;
  while (close < ticks.size() && ticks[close].gripper_target != config.gripper_closed) ++close;
  ASSERT_LT(close, ticks.size()) << "the gripper was never closed";
  const Eigen::Isometry3d& tcp = ticks[close].tcp;
  const double mm = (tcp.translation() - expected_position(index)).norm() * 1e3;
  double deg = 180;
  for (double yaw : {expected_yaw(index), expected_yaw(index) + std::numbers::pi}) {
    const Eigen::Isometry3d want = calib::top_down_pose(expected_position(index), yaw);
    deg = std::min(deg, Eigen::AngleAxisd(tcp.linear().transpose() * want.linear()).angle() / kDeg);
  }
  std::printf("[ e2e ] grasp %d: gripper %.2f mm and %.3f deg from the pose computed from the frame\n", index, mm, deg);
  EXPECT_LE(mm, 5.0);
  EXPECT_LE(deg, 3.0);
  // Then it opened over the place position, and the arm went home.
  size_t open = close;
  while (open < ticks.size() && ticks[open].gripper_target != config.gripper_open) ++open;
  ASSERT_LT(open, ticks.size()) << "the gripper never reopened";
  EXPECT_LT((ticks[open].tcp.translation() - config.place_position_m).norm(), 5e-3);
  EXPECT_LT((ticks.back().q - config.home_rad).cwiseAbs().maxCoeff(), 0.01);
  // No joint ever left its position or speed limits.
  const kin::ArmModel arm = kin::baxter_arm(kin::Limb::left);
  for (const Tick& t : ticks) {
    ASSERT_TRUE(arm.within_limits(t.q));
    for (int i = 0; i < kin::kArmDof; ++i) ASSERT_LE(std::abs(t.qd[i]), arm.joints[i].max_speed * (1 + 1e-9));
  }
  // The joint-trajectory plot was written.
  const cv::Mat plot = cv::imread(dir / "joints.png");
  EXPECT_EQ(plot.cols, 1400);
  EXPECT_EQ(plot.rows, 60 + 7 * 150 + 40);
  // The controller logged each stage.
  const std::string log = controller->err();
  for (const char* s : {"grasp ", "IK solved", "latency:", "pregrasp:", "descend:", "close gripper",
                        "lift:", "place:", "open gripper", "retreat:", "pick-and-place 1 done"})
    EXPECT_NE(log.find(s), std::string::npos) << s << "\n" << log;
}

TEST_F(ControllerEndToEnd, HoldsPositionWhenTheGraspPublisherDies) {
  const dds::Participant participant;
  dds::Reader<msg::JointCommand> commands(participant, topics::kLeftJointCommand, topics::kCommandQos);
  dds::Reader<msg::JointState> states(participant, topics::kJointStates, topics::kStateQos);
  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller", {"--cycles", "1", "--timeout", "120"});
  auto publisher = start_publisher();

  // Wait for the pre-grasp motion to start; its duration is in the log.
  double duration = 0;
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  const std::regex pregrasp(R"(pregrasp: \d+ waypoints, ([0-9.]+) s)");
  while (std::chrono::steady_clock::now() < give_up && duration == 0) {
    std::smatch m;
    const std::string err = controller->err();
    if (std::regex_search(err, m, pregrasp)) duration = std::stod(m[1]);
    ASSERT_TRUE(controller->running()) << err;
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GT(duration, 0.5) << controller->err();

  struct Sample {
    double t;
    std::vector<double> v;
  };
  std::vector<Sample> cmd_log, vel_log;
  const auto t0 = std::chrono::steady_clock::now();
  auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto drain = [&] {
    msg::JointCommand c;
    while (commands.try_take(c)) cmd_log.push_back({now_s(), c.command});
    msg::JointState s;
    while (states.try_take(s))
      vel_log.push_back({now_s(), std::vector<double>(s.velocity.begin(), s.velocity.begin() + 7)});
  };
  while (now_s() < 0.4 * duration) {  // mid-motion
    drain();
    std::this_thread::sleep_for(2ms);
  }
  const double t_kill = now_s();
  publisher->signal(SIGKILL);
  while (now_s() < t_kill + config.grasp_timeout_s + 2.0) {
    drain();
    std::this_thread::sleep_for(2ms);
  }
  // Moving before the kill …
  auto changed = [](const Sample& a, const Sample& b) {
    for (size_t i = 0; i < a.v.size(); ++i)
      if (std::abs(a.v[i] - b.v[i]) > 1e-9) return true;
    return false;
  };
  double last_change = -1, first_after = -1;
  bool moving_before = false;
  size_t after_kill = 0;
  for (size_t k = 1; k < cmd_log.size(); ++k) {
    if (changed(cmd_log[k - 1], cmd_log[k])) {
      last_change = cmd_log[k].t;
      if (cmd_log[k].t > t_kill - 0.3 && cmd_log[k].t <= t_kill) moving_before = true;
    }
    if (cmd_log[k].t > t_kill && first_after < 0) first_after = cmd_log[k].t;
    after_kill += cmd_log[k].t > t_kill;
  }
  EXPECT_TRUE(moving_before) << "the arm was not moving when the publisher died";
  // … held within the watchdog period (plus a command period and the last sample's age) …
  const double held_after = last_change - t_kill;
  std::printf("[ e2e ] publisher killed mid-motion: commands frozen %.3f s later (watchdog %.2f s)\n", held_after,
              config.grasp_timeout_s);
  EXPECT_LE(held_after, config.grasp_timeout_s + 0.15);
  EXPECT_GT(after_kill, 100u) << "the controller must keep commanding the hold";
  // … and the arm itself is still once the joint lag has settled.
  double worst = 0;
  for (const Sample& s : vel_log)
    if (s.t > last_change + 0.5)
      for (double v : s.v) worst = std::max(worst, std::abs(v));
  EXPECT_LT(worst, 1e-3) << "joint speed while holding (rad/s)";
  EXPECT_NE(controller->err().find("watchdog: grasps stale"), std::string::npos) << controller->err();

  // Grasps again: the controller resumes where it stopped and completes the task.
  auto restarted = start_publisher();
  const int code = controller->wait(90s);
  restarted->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(code, 0) << controller->err();
  const json summary = last_json_line(controller->out());
  EXPECT_EQ(summary["result"], "done");
  EXPECT_GE(summary["holds"].get<int>(), 1);  // ours; a loaded machine may add a joint-state hiccup
  EXPECT_LE(summary["grasp_error_mm"].get<double>(), 5.0);
}

// The whole chain with the real edge node: grconv-edge replays a synthetic scene through the reference
// network (imported from ../shared) and publishes its grasps; the controller must put the simulated
// gripper on the pose computed from the grasp the edge node published. The float reference model is slow
// on a small machine, so the grasp watchdog is widened for this run.
TEST_F(ControllerEndToEnd, EdgeNodeGraspsDriveThePick) {
  GRCONV_REQUIRE_SHARED("models/grconvnet3_cornell_rgbd_ch16/epoch_30_iou_0.97");
  ASSERT_TRUE(std::filesystem::exists(program("grconv-edge"))) << "grconv-edge is not built";
  ASSERT_TRUE(std::filesystem::exists(program("grconv"))) << "grconv is not built";
  const std::string model = dir / "reference.grcv", scene = dir / "scene";
  auto import = start("grconv", {"import", "--from",
                                 shared_path("models/grconvnet3_cornell_rgbd_ch16/epoch_30_iou_0.97"), "--out", model});
  ASSERT_EQ(import->wait(120s), 0) << import->err();
  auto synth = start("grconv", {"synth", "--seed", "7", "--count", "1", "--out", scene});
  ASSERT_EQ(synth->wait(120s), 0) << synth->err();
  std::ofstream(dir / "controller.json") << R"({"grasp_timeout_s": 30, "scene_camera_file": ")" << scene
                                         << R"(/camera.json", "comment": "float reference model: slow frames"})";

  const dds::Participant participant;
  dds::Reader<msg::GraspArray> grasps(participant, topics::kGrasps, topics::kGraspsQos);
  auto sim = start("grconv-sim-baxter", {"--record", dir / "sim.jsonl"});
  auto edge = start("grconv-edge",
                    {"--source", "replay:" + scene, "--model", model, "--rate", "2", "--loop", "--threads", "2"});
  auto controller = start("grconv-controller",
                          {"--config", dir / "controller.json", "--cycles", "1", "--timeout", "150"});
  msg::GraspArray array;
  bool have_array = false;
  for (int k = 0; k < 1500 && controller->running(); ++k) have_array = grasps.take(array, 100ms) || have_array;
  const int code = controller->wait(150s);
  edge->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  ASSERT_EQ(code, 0) << controller->err() << edge->err();
  ASSERT_TRUE(have_array);
  const json summary = last_json_line(controller->out());
  ASSERT_EQ(summary["result"], "done") << controller->err();
  const int index = summary["grasp_index"].get<int>();
  ASSERT_LT(index, static_cast<int>(array.grasps.size()));
  const msg::Grasp& g = array.grasps[static_cast<size_t>(index)];
  ASSERT_TRUE(g.depth_valid);

  // The expected pose from the edge node's own numbers (every replayed frame is the same scene).
  const task::PickPlaceConfig c = task::read_pick_place_config(dir / "controller.json");
  const Eigen::Vector3d p_cam(g.x, g.y, g.z);
  Eigen::Vector3d want = c.base_T_camera * p_cam;
  want.z() = std::max(want.z() - c.grasp_depth_m, c.table_z_m + c.table_clearance_m);
  const double yaw = calib::closing_axis_yaw(c.base_T_camera, p_cam, g.angle);
  const std::vector<Tick> ticks = read_record(dir / "sim.jsonl");
  size_t close = 0;
  while (close < ticks.size() && ticks[close].gripper_target != c.gripper_closed) ++close;
  ASSERT_LT(close, ticks.size());
  const Eigen::Isometry3d& tcp = ticks[close].tcp;
  const double mm = (tcp.translation() - want).norm() * 1e3;
  double deg = 180;
  for (double y : {yaw, yaw + std::numbers::pi})
    deg = std::min(deg,
                   Eigen::AngleAxisd(tcp.linear().transpose() * calib::top_down_pose(want, y).linear()).angle() / kDeg);
  std::printf("[ e2e edge ] grasp %d at pixel (%.1f, %.1f), q %.3f: gripper %.2f mm and %.3f deg from its pose\n",
              index, g.u, g.v, g.quality, mm, deg);
  EXPECT_LE(mm, 5.0);
  EXPECT_LE(deg, 3.0);
}

// The duration of the controller's pre-grasp motion once it starts (its log line), 0 if it never does.
double wait_for_pregrasp(ChildProcess& controller) {
  const std::regex pregrasp(R"(pregrasp: \d+ waypoints, ([0-9.]+) s)");
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < give_up && controller.running()) {
    std::smatch m;
    const std::string err = controller.err();
    if (std::regex_search(err, m, pregrasp)) return std::stod(m[1]);
    std::this_thread::sleep_for(20ms);
  }
  return 0;
}

// An edge host whose clock runs 0.8 s ahead (within dds::kFutureStampTolerance, so its arrays are used): the grasp
// watchdog still holds the arm within 1 s of the publisher's death, because ages are measured from reception on
// the controller's clock. On the sender's stamps it would hold only 0.5 + 0.8 s later.
TEST_F(ControllerEndToEnd, WatchdogHoldsOnTheControllersClockWhenThePublishersClockIsAhead) {
  if (kAddressSanitizer)
    GTEST_SKIP() << "libfaketime does not run inside an ASan-instrumented program (the release suite runs this)";
  const dds::Participant participant;
  dds::Reader<msg::JointCommand> commands(participant, topics::kLeftJointCommand, topics::kCommandQos);
  dds::Reader<msg::GraspArray> arrays(participant, topics::kGrasps, topics::kGraspsQos);
  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller", {"--cycles", "1", "--timeout", "120"});
  auto publisher = start_publisher("grasps.json", "+0.8");
  msg::GraspArray a;
  ASSERT_TRUE(arrays.take(a, 30s)) << "no array from the publisher";
  const double ahead_s = static_cast<double>(a.header.stamp.to_ns() - dds::wall_time_ns()) * 1e-9;
  std::printf("[ e2e ] publisher's stamps %.3f s ahead of this host's clock\n", ahead_s);
  ASSERT_GT(ahead_s, 0.6) << "libfaketime did not move the publisher's clock";
  ASSERT_LT(ahead_s, 1.0);

  const double duration = wait_for_pregrasp(*controller);
  ASSERT_GT(duration, 0.5) << controller->err();
  const CommandFreeze freeze = measure_command_freeze(commands, 0.4 * duration, 2.5,
                                                      [&] { publisher->signal(SIGKILL); });
  EXPECT_TRUE(freeze.moving_before_kill) << "the arm was not moving when the publisher died";
  std::printf("[ e2e ] publisher 0.8 s ahead killed mid-motion: commands frozen %.3f s later (watchdog %.2f s)\n",
              freeze.frozen_after_s, config.grasp_timeout_s);
  EXPECT_LE(freeze.frozen_after_s, 1.0);
  EXPECT_GT(freeze.last_command_after_s, 2.0) << "the controller must keep commanding the hold";
  EXPECT_NE(controller->err().find("watchdog: grasps stale"), std::string::npos) << controller->err();
  controller->signal(SIGTERM);
  ASSERT_EQ(controller->wait(10s), 0) << controller->err();
  sim->signal(SIGTERM);
  const json summary = last_json_line(controller->out());
  EXPECT_EQ(summary["grasp_arrays_future"], 0);
  EXPECT_GT(summary["grasp_arrays"].get<uint64_t>(), 0u);
}

// A publisher 30 s ahead: every array is refused and counted; nothing is planned.
TEST_F(ControllerEndToEnd, GraspsStampedFarAheadOfTheControllersClockAreRefusedAndCounted) {
  if (kAddressSanitizer)
    GTEST_SKIP() << "libfaketime does not run inside an ASan-instrumented program (the release suite runs this)";
  const dds::Participant participant;
  dds::Reader<msg::GraspArray> arrays(participant, topics::kGrasps, topics::kGraspsQos);
  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller", {"--cycles", "1", "--timeout", "5"});
  auto publisher = start_publisher("grasps.json", "+30");
  msg::GraspArray a;
  ASSERT_TRUE(arrays.take(a, 30s)) << "no array from the publisher";
  ASSERT_GT(a.header.stamp.to_ns() - dds::wall_time_ns(), 29'000'000'000) << "libfaketime did not move its clock";
  EXPECT_EQ(controller->wait(30s), 2) << "--timeout without a plan" << controller->err();
  publisher->signal(SIGTERM);
  sim->signal(SIGTERM);
  const json summary = last_json_line(controller->out());
  ASSERT_TRUE(summary.is_object()) << controller->out();
  std::printf("[ e2e ] publisher 30 s ahead: %llu arrays refused as stamped in the future\n",
              static_cast<unsigned long long>(summary["grasp_arrays_future"].get<uint64_t>()));
  EXPECT_GT(summary["grasp_arrays_future"].get<uint64_t>(), 10u);
  EXPECT_EQ(summary["grasp_arrays"], 0);
  EXPECT_FALSE(summary.contains("grasp_pose_base"));
  EXPECT_NE(controller->err().find("ahead of this host's clock"), std::string::npos) << controller->err();
}

// Two cameras on one topic (edge nodes started without their namespaces): the controller, calibrated for camA by
// its hand-eye file, plans from camA's grasps only, though camB publishes six times as often; camB is counted and
// the topic reported as mixed.
TEST_F(ControllerEndToEnd, PlansOnlyFromTheCalibratedCamerasGraspsOnAMixedTopic) {
  const FrameGrasp other = grasps_from_frame(11, 0);
  ASSERT_FALSE(other.camera_points.empty());
  json a = frame.message, b = other.message;
  a["camera_id"] = "camA";
  a["rate_hz"] = 10.0;
  b["camera_id"] = "camB";
  b["rate_hz"] = 60.0;
  std::ofstream(dir / "camA.json") << a.dump();
  std::ofstream(dir / "camB.json") << b.dump();
  calib::HandEyeResult hand_eye;
  hand_eye.base_T_camera = config.base_T_camera;
  hand_eye.camera_id = "camA";
  calib::write_hand_eye(dir / "hand_eye.json", hand_eye);

  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller",
                          {"--hand-eye", dir / "hand_eye.json", "--cycles", "1", "--timeout", "60"});
  auto cam_b = start_publisher("camB.json");
  ASSERT_TRUE(eventually(
      [&] { return controller->err().find("ignoring grasp arrays of camera 'camB'") != std::string::npos; }, 30s))
      << controller->err();
  auto cam_a = start_publisher("camA.json");
  ASSERT_GT(wait_for_pregrasp(*controller), 0) << controller->err();
  ASSERT_TRUE(eventually([&] { return controller->err().find("planned from camera") != std::string::npos; }, 10s));
  controller->signal(SIGTERM);
  ASSERT_EQ(controller->wait(10s), 0) << controller->err();
  cam_a->signal(SIGTERM);
  cam_b->signal(SIGTERM);
  sim->signal(SIGTERM);
  const json summary = last_json_line(controller->out());
  ASSERT_TRUE(summary.contains("grasp_pose_base")) << controller->out();
  EXPECT_EQ(summary["camera_id"], "camA");
  EXPECT_EQ(summary["grasp_camera_id"], "camA");
  EXPECT_TRUE(summary["mixed_grasp_topic"].get<bool>());
  EXPECT_GT(summary["other_cameras"]["camB"].get<uint64_t>(), 0u);
  EXPECT_EQ(summary["grasp_arrays_other_camera"], summary["other_cameras"]["camB"]);
  const int index = summary["grasp_index"].get<int>();
  ASSERT_GE(index, 0);
  ASSERT_LT(index, static_cast<int>(frame.camera_points.size()));
  const auto p = summary["grasp_pose_base"]["position_m"].get<std::vector<double>>();
  const Eigen::Vector3d planned(p[0], p[1], p[2]);
  const double mm = (planned - expected_position(index)).norm() * 1e3;
  double nearest_b_mm = 1e9;  // camB's grasps, through the same calibration: what a mixed topic would give
  for (const Eigen::Vector3d& q : other.camera_points) {
    Eigen::Vector3d w = config.base_T_camera * q;
    w.z() = std::max(w.z() - config.grasp_depth_m, config.table_z_m + config.table_clearance_m);
    nearest_b_mm = std::min(nearest_b_mm, (planned - w).norm() * 1e3);
  }
  std::printf("[ e2e ] mixed topic: planned %.2f mm from camA's grasp %d, %.1f mm from camB's nearest\n", mm, index,
              nearest_b_mm);
  EXPECT_LE(mm, 5.0);
  EXPECT_GT(nearest_b_mm, 20.0) << "the two scenes' grasps must be told apart for this test to mean anything";
  EXPECT_NE(controller->err().find("camera: 'camA' only"), std::string::npos) << controller->err();
}

// What RViz sees from a running controller: rt/tf_static places the camera's optical frame (the one the grasp
// arrays name) in the base frame at the hand-eye transform, and rt/grconv/target is the TCP pose the controller
// planned, the same as its summary's grasp_pose_base.
TEST_F(ControllerEndToEnd, PublishesTheCameraInTfAndTheSelectedGraspForRviz) {
  const dds::Participant participant;
  dds::RawReader target(participant, &geometry_msgs_msg_dds__PoseStamped__desc, topics::kTarget, topics::kTargetQos);
  auto sim = start("grconv-sim-baxter", {});
  auto controller = start("grconv-controller", {"--cycles", "1", "--timeout", "60"});
  auto publisher = start_publisher();
  geometry_msgs_msg_dds__PoseStamped_ pose{};
  bool have_pose = false;
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  while (!have_pose && controller->running() && std::chrono::steady_clock::now() < give_up) {
    have_pose = target.take_into(&pose);
    std::this_thread::sleep_for(10ms);
  }
  // Joined late, after the grasps named the camera's frame: transient local still delivers the transform.
  tf2_msgs_msg_dds__TFMessage_ tf{};
  dds::RawReader tf_reader(participant, &tf2_msgs_msg_dds__TFMessage__desc, topics::kTfStatic, topics::kTfStaticQos);
  bool have_tf = false;
  for (int i = 0; i < 500 && !have_tf; ++i) {
    have_tf = tf_reader.take_into(&tf);
    std::this_thread::sleep_for(10ms);
  }
  controller->signal(SIGTERM);
  ASSERT_EQ(controller->wait(30s), 0) << controller->err();
  publisher->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_TRUE(have_pose) << controller->err();
  ASSERT_TRUE(have_tf) << controller->err();
  const json summary = last_json_line(controller->out());
  ASSERT_TRUE(summary.contains("grasp_pose_base")) << controller->out();

  EXPECT_STREQ(pose.header.frame_id, "base");
  const auto want_p = summary["grasp_pose_base"]["position_m"].get<std::vector<double>>();
  const auto want_q = summary["grasp_pose_base"]["rotation_xyzw"].get<std::vector<double>>();
  EXPECT_NEAR(pose.pose.position.x, want_p[0], 1e-9);
  EXPECT_NEAR(pose.pose.position.y, want_p[1], 1e-9);
  EXPECT_NEAR(pose.pose.position.z, want_p[2], 1e-9);
  // The same rotation (q and -q are one rotation): |<q, want>| = 1.
  const double dot = pose.pose.orientation.x * want_q[0] + pose.pose.orientation.y * want_q[1] +
                     pose.pose.orientation.z * want_q[2] + pose.pose.orientation.w * want_q[3];
  EXPECT_NEAR(std::abs(dot), 1.0, 1e-9);

  ASSERT_EQ(tf.transforms._length, 1u);
  const auto& t = tf.transforms._buffer[0];
  EXPECT_STREQ(t.header.frame_id, "base");
  EXPECT_STREQ(t.child_frame_id, "camera_color_optical_frame") << "the frame the grasp arrays name";
  const Eigen::Vector3d p = config.base_T_camera.translation();
  EXPECT_NEAR(t.transform.translation.x, p.x(), 1e-9);
  EXPECT_NEAR(t.transform.translation.y, p.y(), 1e-9);
  EXPECT_NEAR(t.transform.translation.z, p.z(), 1e-9);
  const Eigen::Quaterniond q(config.base_T_camera.linear());
  const auto& r = t.transform.rotation;
  EXPECT_NEAR(std::abs(r.x * q.x() + r.y * q.y() + r.z * q.z() + r.w * q.w()), 1.0, 1e-9);
  dds_sample_free(&pose, &geometry_msgs_msg_dds__PoseStamped__desc, DDS_FREE_CONTENTS);
  dds_sample_free(&tf, &tf2_msgs_msg_dds__TFMessage__desc, DDS_FREE_CONTENTS);
}

}  // namespace
}  // namespace grconv::testing
