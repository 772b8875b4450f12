// The pick-and-place state machine against the simulated arm's dynamics, in-process (no DDS): the full
// cycle, the grasp pose reached, refusals, and the watchdog.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

#include "calib/calib_file.hpp"
#include "calib/frames.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/joint_dynamics.hpp"
#include "calib/task/demo_scene.hpp"
#include "calib/task/pick_place.hpp"
#include "common/shared_data.hpp"
#include "model/base/error.hpp"

namespace grconv::task {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDt = 0.01;

// A grasp on top of a 5 cm object on the demo table, as the camera would report it.
CameraGrasp grasp_at(const PickPlaceConfig& c, const Eigen::Vector3d& top_base, double angle, double quality = 0.9) {
  CameraGrasp g;
  g.p_camera = c.base_T_camera.inverse() * top_base;
  g.angle = angle;
  g.quality = quality;
  g.depth_valid = true;
  return g;
}

struct Rig {
  PickPlaceConfig config;
  kin::ArmModel arm;
  kin::FirstOrderJoints joints;
  kin::SimulatedGripper gripper;
  PickPlaceMachine machine;
  std::vector<CameraGrasp> grasps;
  double t = 0;
  double grasps_stamp = 0, joints_stamp = 0;
  bool feed_grasps = true, feed_joints = true;
  uint64_t frame = 1;
  std::vector<Stage> stages;
  std::vector<ControlEvent> events;
  kin::JointVector last_command;
  bool have_last = false;
  double worst_speed_ratio = 0;

  explicit Rig(const PickPlaceConfig& c, const kin::JointVector& start)
      : config(c),
        arm(kin::baxter_arm(c.limb, c.hand_to_tip_m)),
        joints(arm, 0.05, start),
        gripper(200.0, 50.0),
        machine(c) {}

  void step() {
    t += kDt;
    if (feed_grasps) grasps_stamp = t;
    if (feed_joints) joints_stamp = t;
    ControlInputs in;
    in.now_s = t;
    in.have_joints = true;
    in.q = joints.position();
    in.joints_age_s = t - joints_stamp;
    in.have_grasps = true;
    in.grasps_age_s = t - grasps_stamp;
    in.grasp_frame = frame;
    in.grasps = &grasps;
    in.have_gripper = true;
    in.gripper_position = gripper.position();
    in.gripper_moving = gripper.moving();
    in.gripper_age_s = 0;
    const ControlOutputs& out = machine.step(in);
    if (stages.empty() || stages.back() != out.stage) stages.push_back(out.stage);
    for (auto& e : machine.take_events()) events.push_back(e);
    if (out.send_joints) {
      EXPECT_TRUE(arm.within_limits(out.q_command));
      if (have_last && out.stage != Stage::hold && stages.size() > 1 && stages[stages.size() - 2] != Stage::hold) {
        for (int i = 0; i < kin::kArmDof; ++i)
          worst_speed_ratio = std::max(worst_speed_ratio, std::abs(out.q_command[i] - last_command[i]) / kDt /
                                                              (arm.joints[i].max_speed * config.speed_scale));
      }
      last_command = out.q_command;
      have_last = true;
      joints.set_target(out.q_command);
    }
    if (out.send_gripper) gripper.command(out.gripper_position);
    joints.step(kDt);
    gripper.step(kDt);
  }
  bool run_until(Stage s, double timeout_s) {
    const double end = t + timeout_s;
    while (t < end) {
      step();
      if (machine.stage() == s) return true;
      if (machine.faulted()) return false;
    }
    return false;
  }
  Eigen::Isometry3d tool() const { return kin::forward_kinematics(arm, joints.position()); }
};

kin::JointVector off_home() {
  kin::JointVector q = kin::baxter_neutral();
  q[0] += 0.3;
  q[3] -= 0.2;
  return q;
}

TEST(PickPlace, CompletesTheCycleAndReachesTheGraspPose) {
  const PickPlaceConfig config;
  Rig rig(config, off_home());
  const Eigen::Vector3d top(0.66, 0.12, -0.15);
  const double angle = 0.4;
  rig.grasps = {grasp_at(config, top, angle)};
  ASSERT_TRUE(rig.run_until(Stage::close, 60.0))
      << stage_name(rig.machine.stage()) << " " << rig.machine.fault_reason();
  // The expected pose, computed here from the camera observation: 1.5 cm below the top surface, tool down,
  // closing axis along the image angle (modulo π).
  const Eigen::Vector3d target = top - Eigen::Vector3d(0, 0, config.grasp_depth_m);
  const double yaw = calib::closing_axis_yaw(config.base_T_camera, rig.grasps[0].p_camera, angle);
  const Eigen::Isometry3d tool = rig.tool();
  const double mm = (tool.translation() - target).norm() * 1e3;
  const double tool_yaw = std::atan2(tool.linear()(1, 1), tool.linear()(0, 1));
  const double yaw_err = std::abs(calib::wrap_angle(2 * (tool_yaw - yaw))) / 2;
  const double tilt = std::acos(std::clamp(-tool.linear()(2, 2), -1.0, 1.0));
  std::printf("[ pick ] at close: %.2f mm from the target, yaw error %.3f deg, tilt %.3f deg\n", mm, yaw_err / kDeg,
              tilt / kDeg);
  EXPECT_LE(mm, 5.0);
  EXPECT_LE(yaw_err, 3 * kDeg);
  EXPECT_LE(tilt, 3 * kDeg);

  ASSERT_TRUE(rig.run_until(Stage::done, 60.0)) << stage_name(rig.machine.stage()) << " " << rig.machine.fault_reason();
  // (The machine leaves `waiting` in its first step: the inputs are fresh from the start.)
  const std::vector<Stage> expected{Stage::home, Stage::wait_for_grasp, Stage::pregrasp, Stage::descend, Stage::close,
                                    Stage::lift, Stage::place,          Stage::open,     Stage::retreat, Stage::done};
  EXPECT_EQ(rig.stages, expected);
  EXPECT_EQ(rig.machine.stats().cycles_done, 1);
  std::printf("[ pick ] cycle %.2f s simulated (%.2f s in all), plan %.2f ms\n", rig.machine.stats().last_cycle_s,
              rig.t, rig.machine.stats().last_plan_ms);
  EXPECT_GT(rig.machine.stats().last_cycle_s, 3.0);  // real motions at half the speed limits take seconds
  // Back home, gripper open, and no command ever faster than the scaled speed limits.
  EXPECT_LT((rig.joints.position() - config.home_rad).cwiseAbs().maxCoeff(), 2 * config.settle_rad);
  EXPECT_DOUBLE_EQ(rig.gripper.position(), config.gripper_open);
  EXPECT_LE(rig.worst_speed_ratio, 1.0 + 1e-6);
  // The place went where configured.
  EXPECT_LT((rig.machine.plan()->place.translation() - config.place_position_m).norm(), 1e-12);
}

TEST(PickPlace, RefusesUnreachableAndInvalidGraspsAndTriesTheNext) {
  const PickPlaceConfig config;
  Rig rig(config, config.home_rad);
  CameraGrasp no_depth = grasp_at(config, {0.6, 0.1, -0.15}, 0.0);
  no_depth.depth_valid = false;
  const CameraGrasp off_table = grasp_at(config, {1.6, 0.1, -0.15}, 0.0);   // outside the workspace box
  const CameraGrasp weak = grasp_at(config, {0.6, 0.1, -0.15}, 0.0, 0.05);  // below the quality threshold
  const CameraGrasp good = grasp_at(config, {0.62, 0.2, -0.17}, -0.7);
  rig.grasps = {no_depth, off_table, weak, good};
  ASSERT_TRUE(rig.run_until(Stage::pregrasp, 30.0)) << rig.machine.fault_reason();
  ASSERT_TRUE(rig.machine.plan());
  EXPECT_EQ(rig.machine.plan()->index, 3);
  EXPECT_EQ(rig.machine.stats().grasps_refused, 3);
  std::string log;
  for (const auto& e : rig.events) log += e.text + "\n";
  EXPECT_NE(log.find("refused grasp 0: no valid depth"), std::string::npos) << log;
  EXPECT_NE(log.find("refused grasp 1: target"), std::string::npos) << log;
  EXPECT_NE(log.find("outside the workspace"), std::string::npos) << log;
  EXPECT_NE(log.find("refused grasp 2: quality"), std::string::npos) << log;
}

TEST(PickPlace, WaitsForTheNextFrameWhenNoGraspIsReachable) {
  PickPlaceConfig config;
  Rig rig(config, config.home_rad);
  rig.grasps = {grasp_at(config, {1.6, 0.1, -0.15}, 0.0)};
  ASSERT_TRUE(rig.run_until(Stage::wait_for_grasp, 30.0));
  for (int k = 0; k < 50; ++k) rig.step();
  EXPECT_EQ(rig.machine.stage(), Stage::wait_for_grasp);
  EXPECT_EQ(rig.machine.stats().frames_without_grasp, 1);  // the same frame is not planned twice
  rig.grasps = {grasp_at(config, {0.62, 0.15, -0.17}, 0.2)};
  rig.frame = 2;
  ASSERT_TRUE(rig.run_until(Stage::pregrasp, 5.0));
}

// Acceptance (in-process half): stale grasps mid-motion → the arm stops within the watchdog period and
// stays put; fresh again → the motion resumes and the cycle completes.
TEST(PickPlace, WatchdogHoldsOnStaleGraspsAndResumes) {
  const PickPlaceConfig config;
  Rig rig(config, config.home_rad);
  rig.grasps = {grasp_at(config, {0.70, 0.05, -0.15}, 1.0)};
  ASSERT_TRUE(rig.run_until(Stage::pregrasp, 30.0));
  for (int k = 0; k < 30; ++k) rig.step();  // mid-motion
  ASSERT_EQ(rig.machine.stage(), Stage::pregrasp);
  const double t_stale = rig.t;
  rig.feed_grasps = false;
  ASSERT_TRUE(rig.run_until(Stage::hold, 2.0));
  EXPECT_LE(rig.t - t_stale, config.grasp_timeout_s + 2 * kDt);
  // Within the joint time constant the arm is still; then it does not move at all.
  for (int k = 0; k < 30; ++k) rig.step();
  const kin::JointVector held = rig.joints.position();
  for (int k = 0; k < 200; ++k) rig.step();
  EXPECT_EQ(rig.machine.stage(), Stage::hold);
  EXPECT_LT((rig.joints.position() - held).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(rig.joints.velocity().cwiseAbs().maxCoeff(), 1e-3);
  rig.feed_grasps = true;
  ASSERT_TRUE(rig.run_until(Stage::done, 60.0)) << rig.machine.fault_reason();
  EXPECT_EQ(rig.machine.stats().holds, 1);
}

TEST(PickPlace, WatchdogHoldsTheLastCommandOnStaleJointStates) {
  const PickPlaceConfig config;
  Rig rig(config, config.home_rad);
  rig.grasps = {grasp_at(config, {0.70, 0.05, -0.15}, 1.0)};
  ASSERT_TRUE(rig.run_until(Stage::descend, 30.0));
  rig.step();
  rig.feed_joints = false;
  ASSERT_TRUE(rig.run_until(Stage::hold, 1.0));
  const kin::JointVector cmd = rig.last_command;
  for (int k = 0; k < 100; ++k) rig.step();
  EXPECT_EQ(rig.last_command, cmd);  // nothing new is commanded without knowing where the arm is
  rig.feed_joints = true;
  ASSERT_TRUE(rig.run_until(Stage::done, 60.0)) << rig.machine.fault_reason();
}

TEST(PickPlace, CommandsNothingWithoutAFreshValidJointState) {
  const PickPlaceConfig config;
  PickPlaceMachine m(config);
  std::vector<CameraGrasp> grasps;
  ControlInputs in;
  in.now_s = 1.0;
  in.have_grasps = true;
  in.grasps_age_s = 0;
  in.grasps = &grasps;
  EXPECT_FALSE(m.step(in).send_joints);  // no joint state at all
  in.have_joints = true;
  in.q = config.home_rad;
  in.joints_age_s = 5.0;  // an old one
  EXPECT_FALSE(m.step(in).send_joints);
  in.joints_age_s = 0;
  in.q[2] = std::nan("");  // an invalid one
  EXPECT_FALSE(m.step(in).send_joints);
  in.q = config.home_rad;
  in.q[0] += 0.2;
  const ControlOutputs& out = m.step(in);
  EXPECT_TRUE(out.send_joints);
  EXPECT_EQ(out.stage, Stage::home);
  EXPECT_LT((out.q_command - in.q).cwiseAbs().maxCoeff(), 1e-12);  // starts where the arm is
}

TEST(PickPlaceConfig, ReadsOverridesAndRejectsMistakes) {
  testing::TempDir dir;
  auto write = [&](const std::string& text) {
    std::ofstream(dir / "c.json") << text;
    return dir / "c.json";
  };
  const PickPlaceConfig c = read_pick_place_config(write(R"({"limb": "right", "rate_hz": 50,
      "place_position_m": [0.6, -0.5, -0.1], "cycles": 3, "comment": "demo"})"));
  EXPECT_EQ(c.limb, kin::Limb::right);
  EXPECT_EQ(c.rate_hz, 50.0);
  EXPECT_EQ(c.cycles, 3);
  EXPECT_EQ(c.place_position_m, Eigen::Vector3d(0.6, -0.5, -0.1));
  EXPECT_EQ(c.hover_m, PickPlaceConfig().hover_m);  // untouched keys keep their defaults
  EXPECT_THROW(read_pick_place_config(write(R"({"rate_hz": -1})")), std::exception);
  EXPECT_THROW(read_pick_place_config(write(R"({"rate": 50})")), std::exception);  // typo
  EXPECT_THROW(read_pick_place_config(write(R"({"place_position_m": [0.6, 0.5]})")), std::exception);
  EXPECT_THROW(read_pick_place_config(write(R"({"limb": "middle"})")), std::exception);
  EXPECT_THROW(read_pick_place_config(write(R"({"place_position_m": [0.6, 0.5, -0.5]})")), std::exception);
  EXPECT_THROW(read_pick_place_config(write("[1, 2]")), std::exception);
  EXPECT_THROW(read_pick_place_config(dir / "none.json"), std::exception);
  // A hand-eye file brings its pose and the camera it was calibrated for.
  calib::HandEyeResult he;
  he.base_T_camera = demo_base_T_camera();
  he.base_T_camera.translation().x() += 0.05;
  he.camera_id = "camA";
  calib::write_hand_eye(dir / "he.json", he);
  const PickPlaceConfig h = read_pick_place_config(write(R"({"hand_eye_file": "he.json"})"));
  EXPECT_EQ(h.camera_id, "camA");
  EXPECT_LT((h.base_T_camera.matrix() - he.base_T_camera.matrix()).norm(), 1e-9);
  EXPECT_EQ(PickPlaceConfig().camera_id, "") << "the demo scene's camera has no id";
}

// Integers go through the shared checked getter: no float, and nothing outside int (an unsigned value above
// INT64_MAX must not wrap to a negative one).
TEST(PickPlaceConfig, RefusesIntegersThatAreFloatsOrOutOfRange) {
  testing::TempDir dir;
  auto error_for = [&](const std::string& text) -> std::string {
    std::ofstream(dir / "c.json") << text;
    try {
      read_pick_place_config(dir / "c.json");
    } catch (const Error& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_THAT(error_for(R"({"cycles": 1e53})"), ::testing::HasSubstr("'cycles' must be an integer"));
  EXPECT_THAT(error_for(R"({"cycles": 2.5})"), ::testing::HasSubstr("not a float (2.5)"));
  EXPECT_THAT(error_for(R"({"max_candidates": 18446744073709551615})"),
              ::testing::HasSubstr("'max_candidates' = 18446744073709551615 is outside [-2147483648, 2147483647]"));
  EXPECT_THAT(error_for(R"({"ik_random_seeds": -9223372036854775808})"),
              ::testing::HasSubstr("'ik_random_seeds' = -9223372036854775808 is outside"));
  EXPECT_THAT(error_for(R"({"cycles": true})"), ::testing::HasSubstr("not a boolean"));
  EXPECT_EQ(error_for(R"({"cycles": 2})"), "accepted");
}

}  // namespace
}  // namespace grconv::task
