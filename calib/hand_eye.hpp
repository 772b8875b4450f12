#pragma once
// Eye-to-hand calibration: the camera is fixed, a chessboard rides on the gripper. From N stations of
// (robot base → gripper, from forward kinematics) and (camera → board, from the detected corners) it solves
//     base_T_gripper[i] · gripper_T_board = base_T_camera · camera_T_board[i]
// for base_T_camera with cv::calibrateHandEye (fed the inverted robot poses, as eye-to-hand requires), and
// reports how well the stations agree.
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "calib/camera.hpp"
#include "calib/intrinsics.hpp"

namespace grconv::calib {

struct HandEyeStation {
  Eigen::Isometry3d base_T_gripper;  // robot base ← gripper (maps gripper coordinates into the base frame)
  Eigen::Isometry3d camera_T_board;  // camera ← board
  std::vector<cv::Point2f> corners;  // the detected corners behind camera_T_board (for refine_eye_to_hand)
};

enum class HandEyeMethod { best, tsai, park, horaud, andreff, daniilidis };
std::string method_name(HandEyeMethod m);
HandEyeMethod parse_hand_eye_method(const std::string& name);  // throws grconv::Error

struct HandEyeResult {
  Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d gripper_T_board = Eigen::Isometry3d::Identity();  // estimated board mount on the gripper
  // Residual per station: the board pose seen through the camera vs through the robot (base frame).
  double rms_mm = 0, max_mm = 0, rms_deg = 0, max_deg = 0;
  HandEyeMethod method = HandEyeMethod::park;
  int stations = 0;
  bool refined = false;
  double reprojection_rms_px = -1;  // after refine_eye_to_hand; −1 when not computed
  std::string camera_id;            // the camera calibrated (written as the file's top-level "camera_id" when set)
};

// Needs ≥ 3 stations with distinct orientations; `best` tries every method and keeps the smallest residual.
HandEyeResult calibrate_eye_to_hand(const std::vector<HandEyeStation>& stations,
                                    HandEyeMethod method = HandEyeMethod::best);

// The residual of a given camera pose over the stations (fills gripper_T_board and the residual fields).
void hand_eye_residual(const std::vector<HandEyeStation>& stations, HandEyeResult& result);

// Joint refinement of base_T_camera and gripper_T_board by Levenberg–Marquardt on the corners' reprojection
// error over all stations (every station needs its corners): the linear solvers treat the per-station
// board poses as exact; this weighs each corner's pixel error instead. Keeps `initial` when it does not
// lower the error. Updates the pose residual too.
HandEyeResult refine_eye_to_hand(const std::vector<HandEyeStation>& stations, const Chessboard& board,
                                 const CameraIntrinsics& camera, const HandEyeResult& initial);

// Chessboard corners come in one of two orders (OpenCV may start from either end of a board that looks the
// same turned by π), so some stations' board frames can be turned by π about the board normal, which breaks
// hand-eye. The relative rotation between two stations has the same angle seen by the robot and by the
// camera (hand-eye's invariant): each station in turn keeps or reverses its corner order (re-solving its
// board pose), whichever agrees better with the stations decided before it. Needs the corners; returns how
// many stations were reversed.
int align_board_orders(std::vector<HandEyeStation>& stations, const Chessboard& board, const CameraIntrinsics& camera);

// Camera ← board from detected corners (cv::solvePnP, iterative).
Eigen::Isometry3d board_pose(const std::vector<cv::Point2f>& corners, const Chessboard& board,
                             const CameraIntrinsics& camera);

}  // namespace grconv::calib
