#pragma once
// The options of a cell calibration (grconv-calibrate-cell, docs/controller.md "Calibrating a cell"): the board
// and where it rides on the gripper, how the stations are spread, how the arm moves and settles, and the bounds a
// result must meet before a hand-eye file is written.
#include <Eigen/Geometry>

#include "calib/intrinsics.hpp"
#include "calib/kinematics/inverse.hpp"

namespace grconv::cell {

struct CellConfig {
  calib::Chessboard board{9, 6, 0.025};
  // The board's centre in the tool frame (TCP; z along the fingers, which point down at the stations): the board
  // plane is normal to tool z, its pattern facing back along −z. A rough value: the calibration estimates the
  // mount; this only places the stations.
  Eigen::Vector3d board_centre_in_tool_m{0.0, 0.0, 0.01};
  // Stations.
  int stations = 10;               // to visit (some are held out to validate)
  double board_distance_m = 0.55;  // board centre from the camera, along its optical axis
  double spread_m = 0.07;          // board centres within ± this across the view (and ± half of it in depth)
  double max_tilt_deg = 25;        // board normal tilted up to this from the camera's axis
  double max_yaw_deg = 50;         // board turned up to this about its normal
  double image_margin_px = 20;     // every corner at least this far inside the image (with the rough camera pose)
  double table_z_m = -0.20;        // no tool point on the way below table + clearance
  double table_clearance_m = 0.05;
  // Motion (the pick-and-place defaults).
  double speed_scale = 0.5, max_accel_rad_s2 = 3.0;
  double settle_rad = 0.002;                                 // within this of the station on every joint …
  double still_rad_s = 0.002;                                // … and every joint slower than this (measured) …
  double still_s = 0.15;                                     // … for this long: settled
  double settle_timeout_s = 3.0;                             // after the trajectory ends, else fault
  double joint_state_timeout_s = 0.2, resume_after_s = 0.2;  // the watchdog, as pick-and-place
  double capture_delay_s = 0.05;   // frames received sooner than this after settling are not used
  double capture_timeout_s = 2.0;  // no frame this long after settling: the station is skipped
  int give_up_after = 3;           // no board at the first this many stations: the board is not visible, stop
  kin::IkOptions ik;
  // Bounds (refused outside them: no file).
  int min_stations = 6;                // stations with the board found (solve + held out)
  double hold_out_fraction = 0.25;     // of them kept out of the solve to validate (at least 2)
  double min_rotation_spread_deg = 8;  // RMS spread about the second principal axis (hand-eye needs two axes)
  double max_residual_mm = 3.0;        // held-out RMS: board through the robot vs through the camera
  double max_residual_deg = 0.5;

  void validate() const;  // throws grconv::Error naming the option
};

}  // namespace grconv::cell
