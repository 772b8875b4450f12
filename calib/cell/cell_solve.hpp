#pragma once
// The hand-eye solve of a cell calibration with validation: the stations where the board was found are split into a
// solve set and a held-out set (every k-th station, at least 2), eye-to-hand is solved on the solve set (OpenCV's
// methods, the best kept, then the reprojection refinement of calib/hand_eye.hpp), and the held-out stations, which
// the solve never saw, give the residual: each one's board pose through the robot (measured joints → forward
// kinematics → the solved board mount) against through the camera (its PnP pose → the solved camera pose). The
// result is refused (grconv::Error, no file) when there are too few stations, their measured rotation spread is too
// small, or the held-out residual is above the bounds.
#include <string>
#include <vector>

#include "calib/cell/cell_config.hpp"
#include "calib/cell/stations.hpp"
#include "calib/hand_eye.hpp"

namespace grconv::cell {

struct HeldOutResidual {
  double rms_mm = 0, max_mm = 0, rms_deg = 0, max_deg = 0;
  double reprojection_rms_px = 0;  // held-out corners against the board projected through the robot and the camera
  int stations = 0;
};

struct CellSolution {
  calib::HandEyeResult fit;  // on the solve set (its residual fields: the solve set's)
  HeldOutResidual held_out;
  RotationSpread spread;                             // of the measured board orientations (camera frame)
  std::vector<int> solve_indices, held_out_indices;  // into the stations given
  int reversed_boards = 0;                           // stations whose corners came in the other order
};

// The held-out indices of n stations: every k-th from k − 1, k = round(1 / fraction), at least 2 of them.
std::vector<int> held_out_indices(int n, double fraction);

HeldOutResidual held_out_residual(const std::vector<calib::HandEyeStation>& stations, const std::vector<int>& indices,
                                  const calib::HandEyeResult& fit, const calib::Chessboard& board,
                                  const calib::CameraIntrinsics& camera);

// `stations` need their corners (align_board_orders may reverse some). Throws grconv::Error with the reason when the
// result is outside the bounds.
CellSolution solve_cell(std::vector<calib::HandEyeStation> stations, const calib::CameraIntrinsics& camera,
                        const CellConfig& config, calib::HandEyeMethod method = calib::HandEyeMethod::best);

}  // namespace grconv::cell
