#pragma once
// A serial 7-DoF arm as data: fixed joint origins (URDF xyz/rpy), revolute axes, position and speed limits,
// the fixed transforms before the first joint and after the last one (flange → tool centre point).
#include <Eigen/Geometry>

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace grconv::kin {

inline constexpr int kArmDof = 7;
using JointVector = Eigen::Matrix<double, kArmDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, kArmDof>;

enum class Limb { left, right };
std::string_view limb_name(Limb limb);   // "left" / "right"
Limb parse_limb(std::string_view name);  // throws grconv::Error on anything else

// One revolute joint: the URDF <origin> from the parent link to the joint frame, then rotation about `axis`.
struct RevoluteJoint {
  std::string_view short_name;  // s0 s1 e0 e1 w0 w1 w2
  Eigen::Vector3d xyz;          // m
  Eigen::Vector3d rpy;          // rad, URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)
  Eigen::Vector3d axis;         // unit vector in the joint frame
  double lower, upper;          // rad
  double max_speed;             // rad/s
};

struct ArmModel {
  Limb limb;
  Eigen::Isometry3d base_to_mount;            // base → <limb>_arm_mount
  std::array<RevoluteJoint, kArmDof> joints;  // s0 … w2
  Eigen::Isometry3d flange_to_tool;           // <limb>_wrist → hand → gripper base → gripper tip (TCP)
  // Derived at construction: each joint's fixed origin as a transform.
  std::array<Eigen::Isometry3d, kArmDof> origins;

  std::string joint_name(int i) const;           // "left_s0" …
  std::vector<std::string> joint_names() const;  // all seven, s0 … w2
  JointVector lower() const;
  JointVector upper() const;
  JointVector max_speed() const;
  bool within_limits(const JointVector& q, double margin = 0.0) const;
  JointVector clamp(const JointVector& q) const;
};

// URDF <origin xyz rpy> as a rigid transform.
Eigen::Isometry3d urdf_origin(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

}  // namespace grconv::kin
