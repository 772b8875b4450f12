// grconv-calibrate-cell over real processes on the loopback DDS configuration: grconv-sim-baxter (the arm), the board
// camera (board_camera.cpp: renders the board at the pose the simulated arm reports, seen from a true camera pose the
// calibration does not know, with image noise, published as a ROS 2 camera) and the calibration itself, which opens
// that camera with its ros2: source and drives the arm through DdsRobot.
//  - the written camera pose is within 2 mm and 0.2° of the truth, its held-out residual bounds the error, and a
//    pick-and-place with the written file reaches a grasp seen by the true camera;
//  - refusals, each with no file and a non-zero exit: the board never visible, too few stations, a rotation spread
//    too small, an arm that does not settle;
//  - over ROS 1 (grconv-sim-baxter --ros1, a real roscore): the same accuracy with a hold while joint states stop,
//    and an e-stop mid-calibration that stops the arm, exits 3 and writes no file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "calib/calib_file.hpp"
#include "calib/camera.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/task/demo_scene.hpp"
#include "calib/task/pick_place_config.hpp"
#include "common/eventually.hpp"
#include "common/json_lines.hpp"
#include "common/loopback_dds.hpp"
#include "common/program_test.hpp"
#ifdef GRCONV_WITH_ROS1
#ifndef GRCONV_ROS1_PYTHONPATH
#define GRCONV_ROS1_PYTHONPATH ""  // ros_master.hpp's PYTHONPATH, for rostopic, which these tests do not run
#endif
#include "ros1/ros_master.hpp"
#endif

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

json pose_json(const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.linear());
  return {{"translation_m", {p.translation().x(), p.translation().y(), p.translation().z()}},
          {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

// The true cell: the demo camera moved by 12 mm and turned by 1.5°, the board 4 mm off its nominal mount and turned
// by 2° on it. The calibration starts from the demo camera and the nominal mount.
Eigen::Isometry3d true_base_T_camera() {
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(0.008, -0.007, 0.005);
  offset.linear() = Eigen::AngleAxisd(1.5 * kDeg, Eigen::Vector3d(0.3, -0.8, 0.5).normalized()).toRotationMatrix();
  return offset * task::demo_base_T_camera();
}
Eigen::Isometry3d true_tool_T_board() {
  // Nominal: board centre 0.01 m along tool z, axes with the tool's; origin at the first inner corner (9×6, 25 mm).
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.003, -0.002, 0.012) - t.linear() * Eigen::Vector3d(0.1, 0.0625, 0);
  return t;
}

class CalibrateCell : public ProgramTest {
 protected:
  void SetUp() override {
    dds_env();
    for (const char* p : {"grconv-calibrate-cell", "grconv-sim-baxter", "grconv-controller"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
  }

  std::unique_ptr<ChildProcess> start_camera(bool hide_board = false, const std::string& arm = "dds") {
    const json j = {{"arm", arm},
                    {"base_T_camera", pose_json(true_base_T_camera())},
                    {"tool_T_board", pose_json(true_tool_T_board())},
                    {"hide_board", hide_board},
                    {"namespace", "camera"},
                    {"rate_hz", 15.0}};
    std::ofstream(dir / "camera.json") << j.dump();
    return start_self("GRCONV_TEST_BOARD_CAMERA", dir / "camera.json", "camera");
  }

  std::unique_ptr<ChildProcess> start_self(const char* var, const std::string& value, const std::string& name) {
    static int n = 0;
    const std::string base = dir / (name + std::to_string(n++));
    ::setenv(var, value.c_str(), 1);
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    auto p = std::make_unique<ChildProcess>(std::vector<std::string>{self}, base + ".out", base + ".err");
    ::unsetenv(var);
    return p;
  }

  // The calibration with fast motions (the test's time, not its point) and `extra` options.
  std::unique_ptr<ChildProcess> start_calibration(std::vector<std::string> extra) {
    std::vector<std::string> args = {
        "--out", dir / "hand_eye.json", "--source", "ros2:camera", "--camera-id", "cell_camera", "--speed-scale",
        "1",     "--max-accel",         "8",        "--timeout",   "60"};
    args.insert(args.end(), extra.begin(), extra.end());
    return start("grconv-calibrate-cell", args);
  }

  bool file_written() const { return std::filesystem::exists(dir / "hand_eye.json"); }

  // The written pose against the truth (mm, deg); the file's held-out residual (mm, deg). `residual_bounds_error`:
  // false where the intrinsics were refined from the same frames (an error they share with every station, such as a
  // focal length a little off, moves the pose without showing in the held-out residual).
  void check_written_pose(double& mm, double& deg, double& residual_mm, double& residual_deg,
                          bool residual_bounds_error = true) {
    std::ifstream in(dir / "hand_eye.json");
    const json file = json::parse(in);
    const json& c = file["calibration"];
    const Eigen::Isometry3d written = calib::read_hand_eye(dir / "hand_eye.json");
    const Eigen::Isometry3d truth = true_base_T_camera();
    mm = (written.translation() - truth.translation()).norm() * 1e3;
    deg = Eigen::AngleAxisd(written.linear().transpose() * truth.linear()).angle() / kDeg;
    residual_mm = c["held_out"]["rms_mm"].get<double>();
    residual_deg = c["held_out"]["rms_deg"].get<double>();
    std::printf(
        "[ cell ] camera pose %.3f mm / %.4f deg from the truth; held-out residual %.3f mm / %.4f deg; "
        "spread %.1f deg\n",
        mm, deg, residual_mm, residual_deg, c["rotation_spread_deg"]["principal"][1].get<double>());
    EXPECT_LE(mm, 2.0);
    EXPECT_LE(deg, 0.2);
    // The residual states the error honestly: it bounds it (each held-out station adds its own board-pose noise on
    // top of the camera pose's error), and it is of the same small size.
    if (residual_bounds_error) {
      EXPECT_LE(mm, residual_mm + 0.5);
      EXPECT_LE(deg, residual_deg + 0.05);
    }
    EXPECT_LE(residual_mm, 2.0);
    EXPECT_LE(residual_deg, 0.6);
  }
};

TEST_F(CalibrateCell, WritesTheCameraPoseWithinToleranceAndPicksWithIt) {
  auto sim = start("grconv-sim-baxter", {"--record", dir / "sim.jsonl"});
  auto camera = start_camera();
  auto calibration = start_calibration({"--stations", "8"});
  const int code = calibration->wait(90s);
  ASSERT_EQ(code, 0) << calibration->err();
  ASSERT_TRUE(file_written());
  const json summary = last_json_line(calibration->out());
  EXPECT_EQ(summary["result"], "written") << calibration->out();

  std::ifstream in(dir / "hand_eye.json");
  const json file = json::parse(in);
  EXPECT_EQ(file["type"], "grconv.hand_eye");
  EXPECT_EQ(file["camera_id"], "cell_camera");
  EXPECT_TRUE(file["method"].is_string());
  const json& c = file["calibration"];
  EXPECT_EQ(c["stations_with_board"], 8);
  EXPECT_EQ(c["held_out"]["stations"].get<int>() + c["solve_stations"].get<int>(), 8);
  EXPECT_GE(c["held_out"]["stations"].get<int>(), 2);
  EXPECT_GE(c["rotation_spread_deg"]["principal"][1].get<double>(), 8.0);

  double mm = 0, deg = 0, residual_mm = 0, residual_deg = 0;
  check_written_pose(mm, deg, residual_mm, residual_deg);
  const Eigen::Isometry3d truth = true_base_T_camera();
  camera->signal(SIGTERM);

  // Pick-and-place with the written file: a grasp on an object top the true camera sees, published in that camera's
  // frame; the gripper must reach the true point (the demo's own pick is within 1 mm of its plan).
  const task::PickPlaceConfig config;
  const Eigen::Vector3d top_base(0.62, 0.17, -0.15);
  const Eigen::Vector3d top_camera = truth.inverse() * top_base;
  calib::CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 600;
  k.cx = 319.5;
  k.cy = 239.5;
  const Eigen::Vector2d px = calib::project(k, top_camera);
  // From the camera the file is for: the controller takes only its arrays (the file's camera_id).
  const json grasps = {{"rate_hz", 30.0},
                       {"camera_id", "cell_camera"},
                       {"image_width", 640},
                       {"image_height", 480},
                       {"grasps",
                        {{{"u", px.x()},
                          {"v", px.y()},
                          {"angle", 0.3},
                          {"width_px", 40.0},
                          {"quality", 0.9},
                          {"x", top_camera.x()},
                          {"y", top_camera.y()},
                          {"z", top_camera.z()},
                          {"width_m", 0.04}}}}};
  std::ofstream(dir / "grasps.json") << grasps.dump();
  auto controller = start("grconv-controller",
                          {"--hand-eye", dir / "hand_eye.json", "--cycles", "1", "--timeout", "60"});
  auto publisher = start_self("GRCONV_TEST_GRASP_PUBLISHER", dir / "grasps.json", "publisher");
  const int pick = controller->wait(70s);
  publisher->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  ASSERT_EQ(pick, 0) << controller->err();
  const json pick_summary = last_json_line(controller->out());
  EXPECT_EQ(pick_summary["result"], "done");
  // The simulated TCP when the close command arrived, from the simulator's record.
  Eigen::Vector3d at_close = Eigen::Vector3d::Constant(1e9);
  for (const json& t : json_lines(ChildProcess::slurp(dir / "sim.jsonl"))) {
    if (t["left"]["gripper_target"].get<double>() != config.gripper_closed) continue;
    const auto p = t["left"]["tcp"].get<std::vector<double>>();
    at_close = Eigen::Vector3d(p[0], p[1], p[2]);
    break;
  }
  const Eigen::Vector3d want = top_base - Eigen::Vector3d(0, 0, config.grasp_depth_m);
  const double reach_mm = (at_close - want).norm() * 1e3;
  std::printf("[ cell ] pick with the written file: gripper %.3f mm from the true grasp (plan error %.3f mm)\n",
              reach_mm, pick_summary["grasp_error_mm"].get<double>());
  EXPECT_LE(reach_mm, 3.0);
}

TEST_F(CalibrateCell, RefusesWhenTheBoardIsNeverVisible) {
  auto sim = start("grconv-sim-baxter", {});
  auto camera = start_camera(/*hide_board=*/true);
  auto calibration = start_calibration({"--stations", "6"});
  const int code = calibration->wait(60s);
  EXPECT_EQ(code, 4) << calibration->err();
  EXPECT_FALSE(file_written());
  const std::string log = calibration->err();
  EXPECT_NE(log.find("station 0: board not found"), std::string::npos) << log;
  EXPECT_NE(log.find("board not visible"), std::string::npos) << log;
  EXPECT_NE(log.find("back at the start"), std::string::npos) << log;
  EXPECT_EQ(last_json_line(calibration->out())["result"], "refused");
}

TEST_F(CalibrateCell, RefusesTooFewStationsBeforeMoving) {
  auto sim = start("grconv-sim-baxter", {});
  auto camera = start_camera();
  auto calibration = start_calibration({"--stations", "4"});
  EXPECT_EQ(calibration->wait(30s), 4) << calibration->err();
  EXPECT_FALSE(file_written());
  EXPECT_NE(calibration->err().find("too few stations"), std::string::npos) << calibration->err();
  EXPECT_EQ(calibration->err().find("to station 0"), std::string::npos) << "moved although refused";
}

TEST_F(CalibrateCell, RefusesTooSmallRotationSpreadBeforeMoving) {
  auto sim = start("grconv-sim-baxter", {});
  auto camera = start_camera();
  auto calibration = start_calibration({"--stations", "6", "--max-tilt", "2", "--max-yaw", "2"});
  EXPECT_EQ(calibration->wait(30s), 4) << calibration->err();
  EXPECT_FALSE(file_written());
  EXPECT_NE(calibration->err().find("rotation spread too small"), std::string::npos) << calibration->err();
  EXPECT_EQ(calibration->err().find("to station 0"), std::string::npos) << "moved although refused";
}

TEST_F(CalibrateCell, FaultsWhenTheArmDoesNotSettle) {
  auto sim = start("grconv-sim-baxter", {"--tau", "3"});  // a joint lag far slower than the trajectories
  auto camera = start_camera();
  auto calibration = start_calibration({"--stations", "6", "--settle-timeout", "0.3"});
  EXPECT_EQ(calibration->wait(40s), 3) << calibration->err();
  EXPECT_FALSE(file_written());
  EXPECT_NE(calibration->err().find("station 0: the arm did not settle within 0.30 s"), std::string::npos)
      << calibration->err();
  EXPECT_EQ(last_json_line(calibration->out())["result"], "fault");
}

#ifdef GRCONV_WITH_ROS1
// The same over ROS 1: grconv-sim-baxter --ros1 on a real roscore (127.0.0.1, a free port), the calibration with
// --joint-sink ros1 as on a real Baxter.
class CalibrateCellRos1 : public CalibrateCell {
 protected:
  std::unique_ptr<RosMaster> master;
  void SetUp() override {
    CalibrateCell::SetUp();
    GRCONV_REQUIRE_ROSCORE();
    master = std::make_unique<RosMaster>(dir.str());
    ASSERT_TRUE(master->started());
    ASSERT_TRUE(master->wait_up(60s)) << "roscore did not start:\n" << ChildProcess::slurp(master->log());
  }
  void TearDown() override { master.reset(); }
};

// Also: joint states that stop mid-tour (the simulator pauses them: SIGUSR2) hold the arm, and the tour resumes; the
// intrinsics refined from the station frames stay where the camera's CameraInfo put them.
TEST_F(CalibrateCellRos1, WritesTheCameraPoseWithinToleranceAndHoldsWhileJointStatesStop) {
  auto sim = start("grconv-sim-baxter", {"--ros1"});
  auto camera = start_camera(false, "ros1");
  auto calibration = start_calibration({"--stations", "7", "--joint-sink", "ros1", "--refine-intrinsics"});
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (calibration->err().find("to station 2") == std::string::npos && calibration->running() &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  std::this_thread::sleep_for(300ms);  // mid-motion
  sim->signal(SIGUSR2);                // joint states pause until the watchdog holds the arm …
  EXPECT_TRUE(
      eventually([&] { return calibration->err().find("joint states stale; holding") != std::string::npos; }, 30s))
      << calibration->err();
  sim->signal(SIGUSR2);  // … and come back
  const int code = calibration->wait(90s);
  camera->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(code, 0) << calibration->err();
  ASSERT_TRUE(file_written());
  EXPECT_NE(calibration->err().find("watchdog: joint states stale; holding"), std::string::npos) << calibration->err();
  EXPECT_NE(calibration->err().find("watchdog: joint states fresh again; resuming"), std::string::npos);
  EXPECT_GE(last_json_line(calibration->out())["holds"].get<int>(), 1);
  double mm = 0, deg = 0, residual_mm = 0, residual_deg = 0;
  check_written_pose(mm, deg, residual_mm, residual_deg, /*residual_bounds_error=*/false);
  std::ifstream in(dir / "hand_eye.json");
  const json moved = json::parse(in)["calibration"]["intrinsics_moved"];
  std::printf("[ cell ] refined intrinsics moved fx %+.3f fy %+.3f cx %+.3f cy %+.3f px\n",
              moved["fx_px"].get<double>(), moved["fy_px"].get<double>(), moved["cx_px"].get<double>(),
              moved["cy_px"].get<double>());
  for (const char* key : {"fx_px", "fy_px", "cx_px", "cy_px"})
    EXPECT_LT(std::abs(moved[key].get<double>()), 2.0) << key;
}

TEST_F(CalibrateCellRos1, EstopMidCalibrationStopsTheArmAndWritesNoFile) {
  auto sim = start("grconv-sim-baxter", {"--ros1", "--record", dir / "sim.jsonl"});
  auto camera = start_camera(false, "ros1");
  auto calibration = start_calibration({"--stations", "6", "--joint-sink", "ros1"});
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (calibration->err().find("to station 1") == std::string::npos && calibration->running() &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(calibration->running()) << calibration->err();
  std::this_thread::sleep_for(200ms);  // mid-motion
  sim->signal(SIGUSR1);                // the red button
  const int code = calibration->wait(10s);
  std::this_thread::sleep_for(500ms);  // the arm after the stop: it must not move
  camera->signal(SIGTERM);
  sim->signal(SIGTERM);
  ASSERT_EQ(sim->wait(10s), 0) << sim->err();
  EXPECT_EQ(code, 3) << calibration->err();
  EXPECT_FALSE(file_written());
  EXPECT_FALSE(std::filesystem::exists(dir / "hand_eye.json.partial"));
  EXPECT_NE(calibration->err().find("e-stopped"), std::string::npos) << calibration->err();
  EXPECT_EQ(last_json_line(calibration->out())["result"], "fault");
  // The arm stopped: its last half second recorded is disabled and still.
  const std::vector<json> rec = json_lines(ChildProcess::slurp(dir / "sim.jsonl"));
  ASSERT_GT(rec.size(), 50u);
  EXPECT_FALSE(rec.back()["enabled"].get<bool>());
  const double t_end = rec.back()["t"].get<double>();
  for (const json& t : rec) {
    if (t["t"].get<double>() < t_end - 0.5) continue;
    for (double qd : t["left"]["qd"].get<std::vector<double>>()) EXPECT_LT(std::abs(qd), 1e-6);
  }
}
#endif

}  // namespace
}  // namespace grconv::testing
