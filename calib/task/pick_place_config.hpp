#pragma once
// Everything the pick-and-place controller is tuned by, with the demo scene's values as defaults, and a
// JSON reader that overrides only the keys a file gives (unknown keys are an error: they are typos).
// Keys carry their units: see docs/controller.md for the full list.
#include <Eigen/Geometry>

#include <string>

#include "calib/kinematics/arm_model.hpp"
#include "calib/kinematics/inverse.hpp"

namespace grconv::task {

struct Workspace {  // where grasp targets may lie, base frame (m)
  Eigen::Vector3d min{0.35, -0.15, -0.25};
  Eigen::Vector3d max{0.95, 0.60, 0.30};
  bool contains(const Eigen::Vector3d& p) const;
};

struct PickPlaceConfig {
  kin::Limb limb = kin::Limb::left;
  double hand_to_tip_m;             // default kin::kElectricGripperTip
  Eigen::Isometry3d base_T_camera;  // default demo_base_T_camera()
  std::string camera_id;            // the hand-eye file's camera_id: whose grasps base_T_camera fits ("" = unknown)
  Eigen::Vector3d place_position_m{0.55, 0.50, -0.10};
  double hover_m = 0.12;             // pre-grasp / lift / place-approach height (reference: 0.12)
  double grasp_depth_m = 0.015;      // TCP this far below the observed top surface at the grasp
  double table_z_m = -0.20;          // table surface, base z
  double table_clearance_m = 0.005;  // the TCP never goes lower than table + this
  Workspace workspace;
  double min_quality = 0.2;       // grasps below are ignored (the decoder's own threshold)
  int max_candidates = 5;         // grasps tried per frame, best first
  double straightness_m = 0.003;  // descend/lift: max TCP deviation from the vertical line
  // Motion.
  double rate_hz = 100.0;    // command rate
  double speed_scale = 0.5;  // fraction of the joint speed limits a trajectory may use
  double max_accel_rad_s2 = 3.0;
  double settle_rad = 0.002;      // a motion ends when every joint is this close to its goal
  double settle_timeout_s = 3.0;  // … within this long after the trajectory ends, else fault
  kin::JointVector home_rad;      // default baxter_neutral()
  // Gripper (Baxter scale: 0 closed … 100 open).
  double gripper_open = 100.0, gripper_closed = 0.0, gripper_force = 40.0;
  double gripper_tolerance = 2.0;  // position units: done when this close to the command
  double gripper_timeout_s = 2.0;  // a gripper stage ends after this even without state
  // Watchdog.
  double grasp_timeout_s = 0.5;        // newest grasp array older than this: hold
  double joint_state_timeout_s = 0.2;  // newest joint state older than this: hold
  double resume_after_s = 0.2;         // inputs fresh again for this long: resume
  int cycles = 1;                      // pick-and-place cycles before finishing (0 = run forever)
  kin::IkOptions ik;

  PickPlaceConfig();
  void validate() const;  // throws grconv::Error naming the bad key
};

// Reads a JSON config (keys as in docs/controller.md) over the defaults; "hand_eye_file" loads a
// grconv.hand_eye file (relative to the config's folder) and "scene_camera_file" a synthetic camera.json
// placed on the demo table. Throws grconv::Error naming the file and the key.
PickPlaceConfig read_pick_place_config(const std::string& path);
std::string describe(const PickPlaceConfig& config);  // one line per key, for logs

}  // namespace grconv::task
