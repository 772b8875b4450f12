// The cell calibration's parts in-process (calib/cell): stations generated for the demo cell (in view, reachable,
// spread in rotation), the refusals before moving, the held-out solve on projected corners with noise, and the tour
// against the simulated joint dynamics (every station settled and captured, holds on stale joints, a fault when the
// arm does not settle).
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "calib/cell/cell_solve.hpp"
#include "calib/cell/station_tour.hpp"
#include "calib/cell/stations.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/joint_dynamics.hpp"
#include "calib/synthetic_views.hpp"
#include "calib/task/demo_scene.hpp"
#include "model/base/error.hpp"

namespace grconv::cell {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

calib::CameraIntrinsics demo_camera() {
  calib::CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 600;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

TEST(CellStations, DemoCellStationsAreInViewReachableAndSpread) {
  const kin::ArmModel arm = kin::baxter_arm(kin::Limb::left);
  CellConfig config;
  config.stations = 10;
  const Eigen::Isometry3d camera = task::demo_base_T_camera();
  const StationPlan plan = plan_stations(arm, camera, demo_camera(), config, kin::baxter_neutral());
  ASSERT_EQ(plan.stations.size(), 10u);
  const Eigen::Isometry3d tool_T_board = nominal_tool_T_board(config);
  for (const Station& s : plan.stations) {
    EXPECT_TRUE(arm.within_limits(s.q));
    EXPECT_TRUE(board_in_view(camera, demo_camera(), config.board, s.base_T_tool * tool_T_board, 1.0));
    EXPECT_GT(s.base_T_tool.translation().z(), config.table_z_m + config.table_clearance_m);
  }
  std::printf("[ cell ] %zu stations from %d poses; spread %s\n", plan.stations.size(), plan.candidates_tried,
              plan.spread.describe().c_str());
  EXPECT_GE(plan.spread.principal_deg[1], config.min_rotation_spread_deg);
}

TEST(CellStations, RefusesTooFewStationsAndTooSmallSpread) {
  const kin::ArmModel arm = kin::baxter_arm(kin::Limb::left);
  CellConfig config;
  config.stations = 4;
  EXPECT_THROW(
      {
        try {
          plan_stations(arm, task::demo_base_T_camera(), demo_camera(), config, kin::baxter_neutral());
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("too few stations"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  config.stations = 6;
  config.max_tilt_deg = 2;
  config.max_yaw_deg = 2;
  EXPECT_THROW(
      {
        try {
          plan_stations(arm, task::demo_base_T_camera(), demo_camera(), config, kin::baxter_neutral());
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("rotation spread too small"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
}

TEST(CellStations, RotationSpreadMeasuresTheAxes) {
  // Rotations about one axis only: spread on the first principal axis, none on the second.
  std::vector<Eigen::Matrix3d> one_axis, two_axes;
  for (int i = 0; i < 6; ++i) {
    one_axis.push_back(Eigen::AngleAxisd((i - 2.5) * 8 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix());
    two_axes.push_back(
        Eigen::AngleAxisd((i % 2 ? 10 : -10) * kDeg, i < 3 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
            .toRotationMatrix());
  }
  const RotationSpread a = rotation_spread(one_axis), b = rotation_spread(two_axes);
  EXPECT_NEAR(a.max_pair_deg, 40, 1e-6);
  EXPECT_GT(a.principal_deg[0], 10);
  EXPECT_LT(a.principal_deg[1], 1e-6);
  EXPECT_GT(b.principal_deg[1], 5);
}

TEST(CellSolve, HeldOutResidualBoundsTheErrorAndTheBoundsRefuse) {
  const kin::ArmModel arm = kin::baxter_arm(kin::Limb::left);
  CellConfig config;
  config.stations = 10;
  const calib::CameraIntrinsics k = demo_camera();
  const StationPlan plan = plan_stations(arm, task::demo_base_T_camera(), k, config, kin::baxter_neutral());
  Eigen::Isometry3d truth = task::demo_base_T_camera();
  truth.translation() += Eigen::Vector3d(0.01, -0.005, 0.004);
  const Eigen::Isometry3d tool_T_board = nominal_tool_T_board(config);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.2);
  std::vector<calib::HandEyeStation> stations;
  for (const Station& s : plan.stations) {
    const Eigen::Isometry3d camera_T_board = truth.inverse() * s.base_T_tool * tool_T_board;
    std::vector<cv::Point2f> corners;
    for (const cv::Point3f& p : calib::board_points(config.board)) {
      const Eigen::Vector2d px = calib::project(k, camera_T_board * Eigen::Vector3d(p.x, p.y, p.z));
      corners.emplace_back(float(px.x() + noise(rng)), float(px.y() + noise(rng)));
    }
    stations.push_back({s.base_T_tool, calib::board_pose(corners, config.board, k), corners});
  }
  const CellSolution sol = solve_cell(stations, k, config);
  EXPECT_EQ(sol.held_out_indices.size() + sol.solve_indices.size(), 10u);
  EXPECT_GE(sol.held_out_indices.size(), 2u);
  const double mm = (sol.fit.base_T_camera.translation() - truth.translation()).norm() * 1e3;
  const double deg = kin::rotation_angle(sol.fit.base_T_camera.linear(), truth.linear()) / kDeg;
  std::printf("[ cell ] solve: %.3f mm / %.4f deg from the truth; held out %.3f mm / %.4f deg, %.3f px\n", mm, deg,
              sol.held_out.rms_mm, sol.held_out.rms_deg, sol.held_out.reprojection_rms_px);
  EXPECT_LT(mm, 1.0);
  EXPECT_LT(deg, 0.1);
  EXPECT_LE(mm, sol.held_out.rms_mm + 0.5);
  EXPECT_LT(sol.held_out.reprojection_rms_px, 1.0);
  // A held-out station whose joints were not the ones measured: its residual shows it, and tight bounds refuse.
  std::vector<calib::HandEyeStation> moved = stations;
  for (int i : sol.held_out_indices) moved[size_t(i)].base_T_gripper.translation().x() += 0.01;
  const HeldOutResidual bad = held_out_residual(moved, sol.held_out_indices, sol.fit, config.board, k);
  EXPECT_GT(bad.rms_mm, 8.0);
  config.max_residual_mm = 1e-3;
  EXPECT_THROW(solve_cell(stations, k, config), Error);
  config = CellConfig{};
  stations.resize(4);
  EXPECT_THROW(solve_cell(stations, k, config), Error);
}

// The tour against the simulated joints (first-order lag), 100 Hz.
struct TourRun {
  int captures = 0;
  bool finished = false;
  TourStage last = TourStage::waiting;
};

TourRun run_tour(StationTour& tour, kin::FirstOrderJoints& joints, double seconds, double stale_from = -1,
                 double stale_to = -1, int* holds_seen = nullptr) {
  TourRun r;
  bool capture_pending = false;
  for (double t = 0; t < seconds && !tour.finished(); t += 0.01) {
    TourInputs in;
    in.now_s = t;
    in.have_joints = true;
    in.q = joints.position();
    in.joints_age_s = (t >= stale_from && t < stale_to) ? 1.0 : 0.0;
    in.capture_done = capture_pending;
    capture_pending = false;
    const TourOutputs& out = tour.step(in);
    if (out.capture_requested) {
      ++r.captures;
      capture_pending = true;
      EXPECT_LT((out.q_settled - out.q_command).cwiseAbs().maxCoeff(), 0.0021);
    }
    if (out.stage == TourStage::hold && holds_seen) ++*holds_seen;
    if (out.send_joints) joints.set_target(out.q_command);
    joints.step(0.01);
  }
  r.finished = tour.finished();
  r.last = tour.stage();
  return r;
}

TEST(StationTour, VisitsEveryStationHoldsOnStaleJointsAndFaultsWhenNotSettling) {
  const kin::ArmModel arm = kin::baxter_arm(kin::Limb::left);
  CellConfig config;
  config.stations = 6;
  config.speed_scale = 1;
  config.max_accel_rad_s2 = 8;
  const StationPlan plan = plan_stations(arm, task::demo_base_T_camera(), demo_camera(), config, kin::baxter_neutral());
  std::vector<kin::JointVector> qs;
  for (const Station& s : plan.stations) qs.push_back(s.q);
  {
    kin::FirstOrderJoints joints(arm, 0.05, kin::baxter_neutral());
    StationTour tour(arm, config, qs);
    int holds = 0;
    const TourRun r = run_tour(tour, joints, 60, 1.0, 1.5, &holds);
    EXPECT_TRUE(r.finished);
    EXPECT_EQ(r.last, TourStage::done) << tour.fault_reason();
    EXPECT_EQ(r.captures, 6);
    EXPECT_EQ(tour.holds(), 1);
    EXPECT_GT(holds, 40);  // held through the stale half second
    EXPECT_LT((joints.position() - kin::baxter_neutral()).cwiseAbs().maxCoeff(), 0.03);  // back at the start (τ lag)
  }
  {
    kin::FirstOrderJoints slow(arm, 3.0, kin::baxter_neutral());  // lags far behind every trajectory
    config.settle_timeout_s = 0.3;
    StationTour tour(arm, config, qs);
    const TourRun r = run_tour(tour, slow, 30);
    EXPECT_EQ(r.last, TourStage::fault);
    EXPECT_EQ(r.captures, 0);
    EXPECT_NE(tour.fault_reason().find("did not settle"), std::string::npos) << tour.fault_reason();
  }
}

}  // namespace
}  // namespace grconv::cell
