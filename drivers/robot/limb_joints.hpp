#pragma once
// One arm's joints ("limb" as Baxter's SDK calls an arm) inside a joint state (sensor_msgs/JointState, over DDS
// or ROS, carries every joint of the robot, in the publisher's order, as a name list and a position list). The
// name → index map is resolved once and kept while the publisher's name list stays the same, so the control
// loop does not search strings per sample.
#include <array>
#include <span>
#include <string>
#include <vector>

#include "drivers/robot/robot_interface.hpp"

namespace grconv::robot {

class LimbJoints {
 public:
  // The joints to pick, in the order extract() reports them; throws grconv::Error for none or more than
  // kMaxJoints.
  explicit LimbJoints(std::vector<std::string> names);
  // The arm's positions from a joint state's names and positions; false (q untouched, `why` set) when a joint
  // is missing, the lists' lengths disagree, or a value is not finite. Allocates nothing while the names stay
  // the same and the state is accepted.
  bool extract(const std::vector<std::string>& names, std::span<const double> positions, JointValues& q,
               std::string* why = nullptr);
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> names_;
  std::vector<std::string> resolved_for_;  // the publisher's name list the indices below belong to
  std::array<size_t, kMaxJoints> index_{};
  bool resolved_ = false;
};

}  // namespace grconv::robot
