#pragma once
// Where the controller's kinematic model (calib/kinematics: Baxter's limb, seven joints) meets the robot
// interface, which knows only joint names and counts: the layout the controller claims, the check that the arm
// has the model's joints, and the conversions between kin::JointVector and the interface's joint values.
#include "calib/kinematics/arm_model.hpp"
#include "drivers/robot/robot_interface.hpp"

namespace grconv::controller {

// The model's joints (s0 … w2 of its limb, the limb as the layout's `arm`), and the gripper if `gripper`.
robot::JointLayout arm_layout(const kin::ArmModel& arm, bool gripper);

// Configures `robot` with arm_layout(arm, gripper). Throws grconv::Error before configuring when the hardware's
// joints (where it knows them) are not the model's count, naming both; the robot's own configure() refuses a
// joint it lacks or a gripper it has none of.
void configure_arm(robot::RobotInterface& robot, const kin::ArmModel& arm, bool gripper);

// The model's joint vector as set-points (seven values); allocates nothing.
void set_joints(robot::JointValues& out, const kin::JointVector& q);
// The interface's values as the model's joint vector. Throws grconv::Error unless there are kArmDof of them
// (configure_arm's layout guarantees it); allocates nothing when there are.
kin::JointVector joint_vector(const robot::JointValues& q);

}  // namespace grconv::controller
