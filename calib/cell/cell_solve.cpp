#include "calib/cell/cell_solve.hpp"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "calib/kinematics/forward.hpp"
#include "model/base/error.hpp"

namespace grconv::cell {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string format(const char* fmt, double a, double b, double c = 0, double d = 0) {
  char buf[240];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

}  // namespace

std::vector<int> held_out_indices(int n, double fraction) {
  const int k = std::max(2, static_cast<int>(std::lround(1.0 / fraction)));
  std::vector<int> out;
  for (int i = k - 1; i < n; i += k) out.push_back(i);
  for (int i = n - 1; static_cast<int>(out.size()) < 2 && i >= 0; --i)
    if (std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

HeldOutResidual held_out_residual(const std::vector<calib::HandEyeStation>& stations, const std::vector<int>& indices,
                                  const calib::HandEyeResult& fit, const calib::Chessboard& board,
                                  const calib::CameraIntrinsics& camera) {
  HeldOutResidual r;
  double sum_mm2 = 0, sum_deg2 = 0, sum_px2 = 0;
  int corners = 0;
  const std::vector<cv::Point3f> points = calib::board_points(board);
  const Eigen::Isometry3d camera_T_base = fit.base_T_camera.inverse();
  for (const int i : indices) {
    const calib::HandEyeStation& s = stations[static_cast<size_t>(i)];
    const Eigen::Isometry3d via_robot = s.base_T_gripper * fit.gripper_T_board;
    const Eigen::Isometry3d via_camera = fit.base_T_camera * s.camera_T_board;
    const double mm = (via_robot.translation() - via_camera.translation()).norm() * 1e3;
    const double deg = kin::rotation_angle(via_robot.linear(), via_camera.linear()) / kDeg;
    sum_mm2 += mm * mm;
    sum_deg2 += deg * deg;
    r.max_mm = std::max(r.max_mm, mm);
    r.max_deg = std::max(r.max_deg, deg);
    const Eigen::Isometry3d camera_T_board = camera_T_base * via_robot;
    for (size_t c = 0; c < points.size() && c < s.corners.size(); ++c) {
      const Eigen::Vector3d p = camera_T_board * Eigen::Vector3d(points[c].x, points[c].y, points[c].z);
      if (p.z() <= 0) continue;
      const Eigen::Vector2d px = calib::project(camera, p);
      sum_px2 += (px - Eigen::Vector2d(s.corners[c].x, s.corners[c].y)).squaredNorm();
      ++corners;
    }
    ++r.stations;
  }
  if (r.stations > 0) {
    r.rms_mm = std::sqrt(sum_mm2 / r.stations);
    r.rms_deg = std::sqrt(sum_deg2 / r.stations);
  }
  if (corners > 0) r.reprojection_rms_px = std::sqrt(sum_px2 / corners);
  return r;
}

CellSolution solve_cell(std::vector<calib::HandEyeStation> stations, const calib::CameraIntrinsics& camera,
                        const CellConfig& config, calib::HandEyeMethod method) {
  const int n = static_cast<int>(stations.size());
  if (n < config.min_stations)
    throw Error("too few stations with the board: " + std::to_string(n) + ", at least " +
                std::to_string(config.min_stations) + " are needed");
  CellSolution out;
  out.reversed_boards = calib::align_board_orders(stations, config.board, camera);
  std::vector<Eigen::Matrix3d> rotations;
  for (const auto& s : stations) rotations.push_back(s.camera_T_board.linear());
  out.spread = rotation_spread(rotations);
  if (out.spread.principal_deg[1] < config.min_rotation_spread_deg)
    throw Error("rotation spread too small: the board was seen " + out.spread.describe() +
                "; the second axis needs at least " + format("%.1f°", config.min_rotation_spread_deg, 0));
  out.held_out_indices = held_out_indices(n, config.hold_out_fraction);
  std::vector<calib::HandEyeStation> solve_set;
  for (int i = 0; i < n; ++i) {
    if (std::find(out.held_out_indices.begin(), out.held_out_indices.end(), i) != out.held_out_indices.end()) continue;
    out.solve_indices.push_back(i);
    solve_set.push_back(stations[static_cast<size_t>(i)]);
  }
  const calib::HandEyeResult linear = calib::calibrate_eye_to_hand(solve_set, method);
  out.fit = calib::refine_eye_to_hand(solve_set, config.board, camera, linear);
  out.held_out = held_out_residual(stations, out.held_out_indices, out.fit, config.board, camera);
  if (!(out.held_out.rms_mm <= config.max_residual_mm && out.held_out.rms_deg <= config.max_residual_deg))
    throw Error("held-out residual outside the bounds: " +
                format("RMS %.3f mm %.4f° (bounds %.2f mm %.2f°)", out.held_out.rms_mm, out.held_out.rms_deg,
                       config.max_residual_mm, config.max_residual_deg) +
                " over " + std::to_string(out.held_out.stations) +
                " held-out stations: the board moved on the gripper, the joints were not the ones measured, or the "
                "intrinsics are wrong");
  return out;
}

}  // namespace grconv::cell
