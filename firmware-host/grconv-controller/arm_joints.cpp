#include "grconv-controller/arm_joints.hpp"

#include "model/base/error.hpp"

namespace grconv::controller {

robot::JointLayout arm_layout(const kin::ArmModel& arm, bool gripper) {
  return {std::string(kin::limb_name(arm.limb)), arm.joint_names(), gripper};
}

void configure_arm(robot::RobotInterface& robot, const kin::ArmModel& arm, bool gripper) {
  const std::vector<std::string> hardware = robot.hardware_joints();
  if (!hardware.empty() && hardware.size() != static_cast<size_t>(kin::kArmDof)) {
    std::string names;
    for (const std::string& j : hardware) names += (names.empty() ? "" : ", ") + j;
    throw Error(std::string(robot.name()) + " has " + std::to_string(hardware.size()) + " joints (" + names +
                "), but the controller's kinematic model, Baxter's " + std::string(kin::limb_name(arm.limb)) +
                " limb, has " + std::to_string(kin::kArmDof) + " (" + arm.joint_name(0) + " … " +
                arm.joint_name(kin::kArmDof - 1) + ")");
  }
  robot.configure(arm_layout(arm, gripper));
}

void set_joints(robot::JointValues& out, const kin::JointVector& q) {
  out.resize(kin::kArmDof);
  for (int i = 0; i < kin::kArmDof; ++i) out[static_cast<size_t>(i)] = q[i];
}

kin::JointVector joint_vector(const robot::JointValues& q) {
  if (q.size() != static_cast<size_t>(kin::kArmDof))
    throw Error("the arm reported " + std::to_string(q.size()) + " joints, the kinematic model has " +
                std::to_string(kin::kArmDof));
  return Eigen::Map<const kin::JointVector>(q.data());
}

}  // namespace grconv::controller
