#pragma once
// One limb's seven joints inside a JointState (sensor_msgs/JointState carries every joint of the robot,
// in the publisher's order). The name → index map is resolved once and kept while the publisher's name
// list stays the same, so the control loop does not search strings per sample.
#include <array>
#include <string>
#include <vector>

#include "calib/kinematics/arm_model.hpp"
#include "drivers/dds/messages.hpp"

namespace grconv::robot {

// "left_s0" … "left_w2".
std::vector<std::string> limb_joint_names(kin::Limb limb);

class LimbJoints {
 public:
  explicit LimbJoints(kin::Limb limb);
  // The limb's positions from a JointState; false (q untouched, `why` set) when a joint is missing, the
  // arrays' lengths disagree, or a value is not finite.
  bool extract(const msg::JointState& state, kin::JointVector& q, std::string* why = nullptr);
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> names_;
  std::vector<std::string> resolved_for_;  // the publisher's name list the indices below belong to
  std::array<size_t, kin::kArmDof> index_{};
  bool resolved_ = false;
};

}  // namespace grconv::robot
