#include "drivers/robot/robot_interface.hpp"

#include <algorithm>
#include <cmath>

#include "model/base/error.hpp"

namespace grconv::robot {

JointValues::JointValues(const double* values, std::size_t n) {
  resize(n);
  std::copy(values, values + n, values_.begin());
}

void JointValues::resize(std::size_t n) {
  if (n > kMaxJoints)
    throw Error(std::to_string(n) + " joints: an arm has at most " + std::to_string(kMaxJoints) + " (kMaxJoints)");
  for (std::size_t i = size_; i < n; ++i) values_[i] = 0;
  size_ = n;
}

bool JointValues::all_finite() const {
  return std::all_of(values_.begin(), values_.begin() + static_cast<std::ptrdiff_t>(size_),
                     [](double v) { return std::isfinite(v); });
}

bool JointValues::operator==(const JointValues& other) const {
  return size_ == other.size_ &&
         std::equal(values_.begin(), values_.begin() + static_cast<std::ptrdiff_t>(size_), other.values_.begin());
}

void check_layout(const JointLayout& layout, const char* arm) {
  if (layout.joints.empty()) throw Error(std::string(arm) + ": the joint layout names no joint");
  if (layout.joints.size() > kMaxJoints)
    throw Error(std::string(arm) + ": the joint layout names " + std::to_string(layout.joints.size()) +
                " joints, more than " + std::to_string(kMaxJoints) + " (kMaxJoints)");
  for (std::size_t i = 0; i < layout.joints.size(); ++i) {
    if (layout.joints[i].empty()) throw Error(std::string(arm) + ": joint " + std::to_string(i) + " has no name");
    for (std::size_t k = 0; k < i; ++k)
      if (layout.joints[k] == layout.joints[i])
        throw Error(std::string(arm) + ": the joint layout names '" + layout.joints[i] + "' twice");
  }
}

void check_command(const ArmCommand& command, const JointLayout& layout, const char* arm) {
  if (command.send_joints) {
    if (command.q.size() != layout.joints.size())
      throw Error(std::string(arm) + ": " + std::to_string(command.q.size()) + " set-points for " +
                  std::to_string(layout.joints.size()) + " joints");
    if (!command.q.all_finite()) throw Error(std::string(arm) + ": non-finite joint position");
  }
  if (command.send_gripper) {
    if (!layout.gripper) throw Error(std::string(arm) + ": a gripper command, but configure() claimed no gripper");
    if (!std::isfinite(command.gripper_position) || command.gripper_position < 0 || command.gripper_position > 100)
      throw Error(std::string(arm) + ": gripper position " + std::to_string(command.gripper_position) +
                  " outside 0..100");
    if (!std::isfinite(command.gripper_force) || command.gripper_force < 0)
      throw Error(std::string(arm) + ": gripper force " + std::to_string(command.gripper_force) + " is not >= 0");
  }
}

}  // namespace grconv::robot
