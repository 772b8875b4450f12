#pragma once
// One cell calibration from start to file: the camera (first frame: intrinsics), the arm (configured, active, a
// fresh joint state), the stations, the tour at the command rate (read → StationTour::step → write, frames taken at
// each settled station), the solve with held-out validation, and the hand-eye file, written only when every bound
// holds. Exit status: 0 written, 1 bad input, 2 timeout, 3 arm fault (e-stop, not settling, a refused command),
// 4 refused (board not visible, too few stations, rotation spread or residual outside the bounds).
#include <string>

#include "calib/cell/cell_config.hpp"
#include "calib/hand_eye.hpp"
#include "calib/kinematics/arm_model.hpp"

namespace grconv::cell {

struct RunOptions {
  std::string out;  // the hand-eye file
  std::string source;
  std::string intrinsics;  // a file instead of the camera's own (CameraInfo)
  std::string camera_id = "camera";
  std::string camera_guess, scene_camera;  // the rough camera pose: a hand-eye file or a scene camera.json
  std::string joint_sink = "dds", can_config, robot_namespace;
  kin::Limb limb = kin::Limb::left;
  double hand_to_tip_m = -1;  // -1: the electric gripper's
  calib::HandEyeMethod method = calib::HandEyeMethod::best;
  bool refine_intrinsics = false;
  std::string intrinsics_out;  // where the refined intrinsics go (with refine_intrinsics)
  double rate_hz = 100, timeout_s = 0, first_frame_timeout_s = 10;
  int domain = -1;
  CellConfig cell;
};

int run_cell_calibration(const RunOptions& options);

}  // namespace grconv::cell
