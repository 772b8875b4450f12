#include "drivers/robot/limb_joints.hpp"

#include <cmath>

namespace grconv::robot {

std::vector<std::string> limb_joint_names(kin::Limb limb) {
  static constexpr const char* kShort[kin::kArmDof] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  std::vector<std::string> names;
  for (const char* s : kShort) names.push_back(std::string(kin::limb_name(limb)) + "_" + s);
  return names;
}

LimbJoints::LimbJoints(kin::Limb limb) : names_(limb_joint_names(limb)) {}

bool LimbJoints::extract(const std::vector<std::string>& names, std::span<const double> positions, kin::JointVector& q,
                         std::string* why) {
  if (positions.size() != names.size()) {
    if (why)
      *why = "joint state has " + std::to_string(names.size()) + " names but " + std::to_string(positions.size()) +
             " positions";
    return false;
  }
  if (!resolved_ || names != resolved_for_) {
    resolved_ = false;
    for (int i = 0; i < kin::kArmDof; ++i) {
      size_t k = 0;
      while (k < names.size() && names[k] != names_[static_cast<size_t>(i)]) ++k;
      if (k == names.size()) {
        if (why) *why = "joint state lacks " + names_[static_cast<size_t>(i)];
        return false;
      }
      index_[static_cast<size_t>(i)] = k;
    }
    resolved_for_ = names;
    resolved_ = true;
  }
  kin::JointVector out;
  for (int i = 0; i < kin::kArmDof; ++i) {
    out[i] = positions[index_[static_cast<size_t>(i)]];
    if (!std::isfinite(out[i])) {
      if (why) *why = "joint state has a non-finite " + names_[static_cast<size_t>(i)];
      return false;
    }
  }
  q = out;
  return true;
}

}  // namespace grconv::robot
