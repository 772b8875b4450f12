#pragma once
// The Baxter SDK's ROS 1 topic names (RSDK 1.2), used by the robot interface and the simulated robot alike.
#include <string>

#include "calib/kinematics/arm_model.hpp"

namespace grconv::ros1 {

inline constexpr const char* kJointStates = "/robot/joint_states";      // sensor_msgs/JointState, 100 Hz
inline constexpr const char* kRobotState = "/robot/state";              // baxter_core_msgs/AssemblyState
inline constexpr const char* kSuperEnable = "/robot/set_super_enable";  // std_msgs/Bool
inline constexpr int kPositionMode = 1;                                 // JointCommand::POSITION_MODE

inline std::string joint_command_topic(kin::Limb limb) {  // baxter_core_msgs/JointCommand
  return "/robot/limb/" + std::string(kin::limb_name(limb)) + "/joint_command";
}
inline std::string gripper_command_topic(kin::Limb limb) {  // baxter_core_msgs/EndEffectorCommand
  return "/robot/end_effector/" + std::string(kin::limb_name(limb)) + "_gripper/command";
}
inline std::string gripper_state_topic(kin::Limb limb) {  // baxter_core_msgs/EndEffectorState
  return "/robot/end_effector/" + std::string(kin::limb_name(limb)) + "_gripper/state";
}

// Starts roscpp in this process once (later calls do nothing). The program keeps its own SIGINT handling;
// the master and this node's address come from ROS_MASTER_URI and ROS_IP / ROS_HOSTNAME as for any node.
void init_node(const std::string& name);

}  // namespace grconv::ros1
