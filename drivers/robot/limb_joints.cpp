#include "drivers/robot/limb_joints.hpp"

#include <cmath>

#include "model/base/error.hpp"

namespace grconv::robot {

LimbJoints::LimbJoints(std::vector<std::string> names) : names_(std::move(names)) {
  if (names_.empty() || names_.size() > kMaxJoints)
    throw Error("joint state: " + std::to_string(names_.size()) + " joints to pick, not 1 … " +
                std::to_string(kMaxJoints));
}

bool LimbJoints::extract(const std::vector<std::string>& names, std::span<const double> positions, JointValues& q,
                         std::string* why) {
  if (positions.size() != names.size()) {
    if (why)
      *why = "joint state has " + std::to_string(names.size()) + " names but " + std::to_string(positions.size()) +
             " positions";
    return false;
  }
  const size_t n = names_.size();
  if (!resolved_ || names != resolved_for_) {
    resolved_ = false;
    for (size_t i = 0; i < n; ++i) {
      size_t k = 0;
      while (k < names.size() && names[k] != names_[i]) ++k;
      if (k == names.size()) {
        if (why) *why = "joint state lacks " + names_[i];
        return false;
      }
      index_[i] = k;
    }
    resolved_for_ = names;
    resolved_ = true;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(positions[index_[i]])) {
      if (why) *why = "joint state has a non-finite " + names_[i];
      return false;
    }
  }
  q.resize(n);
  for (size_t i = 0; i < n; ++i) q[i] = positions[index_[i]];
  return true;
}

}  // namespace grconv::robot
