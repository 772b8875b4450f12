#pragma once
// Forward kinematics and the geometric Jacobian of an ArmModel (base frame, at the tool centre point).
#include "calib/kinematics/arm_model.hpp"

namespace grconv::kin {

// Base → tool centre point.
Eigen::Isometry3d forward_kinematics(const ArmModel& arm, const JointVector& q);

// Base → each joint frame (after its fixed origin, before its rotation) and base → tool.
struct ChainFrames {
  std::array<Eigen::Isometry3d, kArmDof> joint;
  Eigen::Isometry3d tool;
};
void chain_frames(const ArmModel& arm, const JointVector& q, ChainFrames& out);

// Rows 0–2: linear velocity of the tool point, rows 3–5: angular velocity, both in the base frame.
Jacobian jacobian(const ArmModel& arm, const JointVector& q);

// Rotation error as a rotation vector (axis × angle, base frame) taking `from` to `to`.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to);
// Angle (rad) between two orientations.
double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace grconv::kin
