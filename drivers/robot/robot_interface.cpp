#include "drivers/robot/robot_interface.hpp"

#include <cmath>

#include "model/base/error.hpp"

namespace grconv::robot {

void check_command(const ArmCommand& command, const char* arm) {
  if (command.send_joints && !command.q.allFinite()) throw Error(std::string(arm) + ": non-finite joint position");
  if (command.send_gripper) {
    if (!std::isfinite(command.gripper_position) || command.gripper_position < 0 || command.gripper_position > 100)
      throw Error(std::string(arm) + ": gripper position " + std::to_string(command.gripper_position) +
                  " outside 0..100");
    if (!std::isfinite(command.gripper_force) || command.gripper_force < 0)
      throw Error(std::string(arm) + ": gripper force " + std::to_string(command.gripper_force) + " is not >= 0");
  }
}

}  // namespace grconv::robot
