#include "calib/kinematics/arm_model.hpp"

#include <algorithm>

#include "model/base/error.hpp"

namespace grconv::kin {

std::string_view limb_name(Limb limb) { return limb == Limb::left ? "left" : "right"; }

Limb parse_limb(std::string_view name) {
  if (name == "left") return Limb::left;
  if (name == "right") return Limb::right;
  throw Error("unknown limb '" + std::string(name) + "' (expected left or right)");
}

Eigen::Isometry3d urdf_origin(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = xyz;
  return t;
}

std::string ArmModel::joint_name(int i) const {
  return std::string(limb_name(limb)) + "_" + std::string(joints.at(static_cast<size_t>(i)).short_name);
}

std::vector<std::string> ArmModel::joint_names() const {
  std::vector<std::string> names;
  for (int i = 0; i < kArmDof; ++i) names.push_back(joint_name(i));
  return names;
}

JointVector ArmModel::lower() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = joints[i].lower;
  return v;
}

JointVector ArmModel::upper() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = joints[i].upper;
  return v;
}

JointVector ArmModel::max_speed() const {
  JointVector v;
  for (int i = 0; i < kArmDof; ++i) v[i] = joints[i].max_speed;
  return v;
}

bool ArmModel::within_limits(const JointVector& q, double margin) const {
  for (int i = 0; i < kArmDof; ++i) {
    if (!(q[i] >= joints[i].lower + margin && q[i] <= joints[i].upper - margin)) return false;
  }
  return true;
}

JointVector ArmModel::clamp(const JointVector& q) const {
  JointVector out;
  for (int i = 0; i < kArmDof; ++i) out[i] = std::clamp(q[i], joints[i].lower, joints[i].upper);
  return out;
}

}  // namespace grconv::kin
