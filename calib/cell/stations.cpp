#include "calib/cell/stations.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/inverse.hpp"
#include "model/base/error.hpp"

namespace grconv::cell {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

// Van der Corput radical inverse in `base`: a low-discrepancy sequence in [0, 1), so the first n candidates
// already cover the view evenly.
double radical_inverse(int i, int base) {
  double f = 1, r = 0;
  for (int n = i; n > 0; n /= base) {
    f /= base;
    r += f * (n % base);
  }
  return r;
}

// Joint-space straight line a → b: every sampled tool point stays above the table plus clearance.
bool approach_clears_table(const kin::ArmModel& arm, const kin::JointVector& a, const kin::JointVector& b,
                           double min_z) {
  for (int s = 0; s <= 20; ++s) {
    const kin::JointVector q = a + (b - a) * (s / 20.0);
    if (kin::forward_kinematics(arm, q).translation().z() < min_z) return false;
  }
  return true;
}

}  // namespace

std::string RotationSpread::describe() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "RMS %.1f° / %.1f° / %.1f° about the principal axes, largest between two %.1f°",
                principal_deg[0], principal_deg[1], principal_deg[2], max_pair_deg);
  return buf;
}

RotationSpread rotation_spread(const std::vector<Eigen::Matrix3d>& rotations) {
  RotationSpread s;
  if (rotations.size() < 2) return s;
  // Rotation vectors relative to the first, then about their mean: small-angle statistics of the orientations.
  std::vector<Eigen::Vector3d> v;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& r : rotations) {
    v.push_back(rotation_vector(rotations.front().transpose() * r));
    mean += v.back();
  }
  mean /= static_cast<double>(v.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : v) cov += (x - mean) * (x - mean).transpose();
  cov /= static_cast<double>(v.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  for (int i = 0; i < 3; ++i) s.principal_deg[i] = std::sqrt(std::max(0.0, eig.eigenvalues()[2 - i])) / kDeg;
  for (size_t i = 0; i < rotations.size(); ++i)
    for (size_t j = i + 1; j < rotations.size(); ++j)
      s.max_pair_deg = std::max(s.max_pair_deg, kin::rotation_angle(rotations[i], rotations[j]) / kDeg);
  return s;
}

Eigen::Isometry3d nominal_tool_T_board(const CellConfig& config) {
  const calib::Chessboard& b = config.board;
  const Eigen::Vector3d centre_in_board(0.5 * (b.cols - 1) * b.square, 0.5 * (b.rows - 1) * b.square, 0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();  // board axes = tool axes: board z along the fingers
  t.translation() = config.board_centre_in_tool_m - centre_in_board;
  return t;
}

bool board_in_view(const Eigen::Isometry3d& base_T_camera, const calib::CameraIntrinsics& camera,
                   const calib::Chessboard& board, const Eigen::Isometry3d& base_T_board, double margin_px) {
  const Eigen::Isometry3d camera_T_board = base_T_camera.inverse() * base_T_board;
  // The pattern faces −board z: the camera must be on that side, less than 70° off the normal.
  const Eigen::Vector3d centre = camera_T_board * Eigen::Vector3d(0.5 * (board.cols - 1) * board.square,
                                                                  0.5 * (board.rows - 1) * board.square, 0);
  const Eigen::Vector3d normal_to_pattern = -camera_T_board.linear().col(2);
  if (centre.z() <= 0.05 || normal_to_pattern.dot(-centre.normalized()) < std::cos(70 * kDeg)) return false;
  for (const cv::Point3f& p : calib::board_points(board)) {
    const Eigen::Vector3d c = camera_T_board * Eigen::Vector3d(p.x, p.y, p.z);
    if (c.z() <= 0.05) return false;
    const Eigen::Vector2d px = calib::project(camera, c);
    if (px.x() < margin_px || px.y() < margin_px || px.x() > camera.width - 1 - margin_px ||
        px.y() > camera.height - 1 - margin_px)
      return false;
  }
  return true;
}

StationPlan plan_stations(const kin::ArmModel& arm, const Eigen::Isometry3d& base_T_camera_guess,
                          const calib::CameraIntrinsics& camera, const CellConfig& config,
                          const kin::JointVector& q_start) {
  config.validate();
  camera.validate();
  if (config.stations < config.min_stations)
    throw Error("too few stations: " + std::to_string(config.stations) + " asked for, at least " +
                std::to_string(config.min_stations) + " are needed (" +
                "3 or more to solve and 2 or more held out to validate)");
  const Eigen::Isometry3d tool_T_board = nominal_tool_T_board(config);
  const Eigen::Matrix3d cam = base_T_camera_guess.linear();
  const Eigen::Vector3d aim = base_T_camera_guess.translation() + cam.col(2) * config.board_distance_m;
  const double min_z = config.table_z_m + config.table_clearance_m;
  StationPlan plan;
  std::vector<Eigen::Matrix3d> board_rotations;
  kin::JointVector seed = q_start;
  const int max_candidates = 12 * config.stations;
  for (int k = 0; k < max_candidates && static_cast<int>(plan.stations.size()) < config.stations; ++k) {
    ++plan.candidates_tried;
    // Position: a low-discrepancy spread across the view and in depth. Orientation: facing the camera, tilted
    // about an axis in the board plane that turns by the golden angle from one candidate to the next (so
    // consecutive stations tilt about different axes), by 60–100 % of the largest tilt, and turned about the
    // normal back and forth.
    const double dx = (2 * radical_inverse(k + 1, 2) - 1) * config.spread_m;
    const double dy = (2 * radical_inverse(k + 1, 3) - 1) * config.spread_m;
    const double dz = (2 * radical_inverse(k + 1, 5) - 1) * 0.5 * config.spread_m;
    const Eigen::Vector3d centre = aim + cam.col(0) * dx + cam.col(1) * dy + cam.col(2) * dz;
    const double axis_angle = k * 2.399963229728653;
    const double tilt = config.max_tilt_deg * kDeg * (0.6 + 0.4 * radical_inverse(k + 1, 7));
    const double yaw = config.max_yaw_deg * kDeg * std::sin(1.9 * k + 0.5);
    const Eigen::Vector3d tilt_axis(std::cos(axis_angle), std::sin(axis_angle), 0);
    Eigen::Isometry3d base_T_board_centre = Eigen::Isometry3d::Identity();
    base_T_board_centre.linear() = cam * Eigen::AngleAxisd(tilt, tilt_axis).toRotationMatrix() *
                                   Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    base_T_board_centre.translation() = centre;
    // The board frame's origin is its first corner: place the centre, not the corner, at `centre`.
    const Eigen::Isometry3d tool_T_centre = Eigen::Translation3d(config.board_centre_in_tool_m) *
                                            Eigen::Isometry3d::Identity();
    const Eigen::Isometry3d base_T_tool = base_T_board_centre * tool_T_centre.inverse();
    const Eigen::Isometry3d base_T_board = base_T_tool * tool_T_board;
    if (!board_in_view(base_T_camera_guess, camera, config.board, base_T_board, config.image_margin_px)) continue;
    if (base_T_tool.translation().z() < min_z) continue;
    const kin::IkResult ik = kin::solve_ik(arm, base_T_tool, seed, config.ik);
    if (!ik.ok || !arm.within_limits(ik.q)) continue;
    if (!approach_clears_table(arm, seed, ik.q, min_z)) continue;
    plan.stations.push_back({ik.q, kin::forward_kinematics(arm, ik.q)});
    board_rotations.push_back((plan.stations.back().base_T_tool * tool_T_board).linear());
    seed = ik.q;
  }
  plan.spread = rotation_spread(board_rotations);
  if (static_cast<int>(plan.stations.size()) < config.stations)
    throw Error("only " + std::to_string(plan.stations.size()) + " of " + std::to_string(config.stations) +
                " stations can be reached with the board in the camera's view (" +
                std::to_string(plan.candidates_tried) +
                " poses tried): check the rough camera pose, the board distance and the arm");
  if (plan.spread.principal_deg[1] < config.min_rotation_spread_deg)
    throw Error("rotation spread too small: " + plan.spread.describe() + "; the second axis needs at least " +
                std::to_string(config.min_rotation_spread_deg) + "° (raise the tilt or the yaw)");
  return plan;
}

}  // namespace grconv::cell
