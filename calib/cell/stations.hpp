#pragma once
// The stations of a cell calibration, generated for the arm in use: board poses in the camera's view (every corner
// inside the image, seen from the front, projected with the rough camera pose), spread in rotation, each reached by
// the same IK as pick-and-place (seeded from the station before, so neighbours stay close in joint space), within
// the joint limits, with the straight joint-space approach from the station before keeping the tool above the
// table. Deterministic: the same inputs give the same stations.
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "calib/camera.hpp"
#include "calib/cell/cell_config.hpp"
#include "calib/kinematics/arm_model.hpp"

namespace grconv::cell {

// How far a set of orientations is spread: the RMS rotation (deg) about each principal axis of their rotation
// vectors (relative to their mean), largest first, and the largest angle between any two of them. Hand-eye needs
// rotation about two axes at least: principal_deg[1] is what the bound checks.
struct RotationSpread {
  double principal_deg[3] = {0, 0, 0};
  double max_pair_deg = 0;
  std::string describe() const;
};
RotationSpread rotation_spread(const std::vector<Eigen::Matrix3d>& rotations);

struct Station {
  kin::JointVector q;             // the joints to command
  Eigen::Isometry3d base_T_tool;  // forward kinematics at q
};

struct StationPlan {
  std::vector<Station> stations;
  RotationSpread spread;  // of the board orientations
  int candidates_tried = 0;
};

// The board's pose on the tool from the configuration's rough mount (board frame: OpenCV's, origin at the first
// inner corner).
Eigen::Isometry3d nominal_tool_T_board(const CellConfig& config);

// True when every board corner at `base_T_board` projects at least `margin_px` inside the image of the camera at
// `base_T_camera`, and the board faces it (its pattern side towards the camera, less than 70° off).
bool board_in_view(const Eigen::Isometry3d& base_T_camera, const calib::CameraIntrinsics& camera,
                   const calib::Chessboard& board, const Eigen::Isometry3d& base_T_board, double margin_px);

// Throws grconv::Error when fewer than config.stations poses can be reached in view, or their rotation spread is
// below config.min_rotation_spread_deg (the message has the spread), or fewer stations than config.min_stations
// are asked for.
StationPlan plan_stations(const kin::ArmModel& arm, const Eigen::Isometry3d& base_T_camera_guess,
                          const calib::CameraIntrinsics& camera, const CellConfig& config,
                          const kin::JointVector& q_start);

}  // namespace grconv::cell
