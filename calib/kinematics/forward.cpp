#include "calib/kinematics/forward.hpp"

namespace grconv::kin {

void chain_frames(const ArmModel& arm, const JointVector& q, ChainFrames& out) {
  Eigen::Isometry3d t = arm.base_to_mount;
  for (int i = 0; i < kArmDof; ++i) {
    t = t * arm.origins[i];
    out.joint[i] = t;
    t = t * Eigen::AngleAxisd(q[i], arm.joints[i].axis);
  }
  out.tool = t * arm.flange_to_tool;
}

Eigen::Isometry3d forward_kinematics(const ArmModel& arm, const JointVector& q) {
  ChainFrames f;
  chain_frames(arm, q, f);
  return f.tool;
}

Jacobian jacobian(const ArmModel& arm, const JointVector& q) {
  ChainFrames f;
  chain_frames(arm, q, f);
  Jacobian j;
  const Eigen::Vector3d tip = f.tool.translation();
  for (int i = 0; i < kArmDof; ++i) {
    // The rotation about the joint's own axis leaves that axis unchanged, so the pre-rotation frame serves.
    const Eigen::Vector3d z = f.joint[i].linear() * arm.joints[i].axis;
    j.block<3, 1>(0, i) = z.cross(tip - f.joint[i].translation());
    j.block<3, 1>(3, i) = z;
  }
  return j;
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to) {
  const Eigen::AngleAxisd aa(to * from.transpose());
  return aa.axis() * aa.angle();
}

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  // Through the quaternion: acos of the trace loses half the digits near zero.
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace grconv::kin
