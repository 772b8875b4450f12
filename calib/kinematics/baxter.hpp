#pragma once
// Rethink Baxter's arms (both limbs) from the published URDF, and the docs/contract.md, "Robot" limits.
#include "calib/kinematics/arm_model.hpp"

namespace grconv::kin {

// Hand → gripper tip along the hand's z axis (m). Rethink electric gripper (baxter.urdf.xacro's end effector:
// extended_narrow fingers, paddle tips): gripper_base 0.025 + endpoint (finger 0.1127 + 0.02) = 0.1577.
inline constexpr double kElectricGripperTip = 0.025 + 0.1127 + 0.02;
// The flattened baxter.urdf (no gripper fitted): gripper_base 0 + endpoint 0.025.
inline constexpr double kNoGripperTip = 0.025;

// The arm model for one limb; `hand_to_tip` places the tool centre point on the hand's z axis.
ArmModel baxter_arm(Limb limb, double hand_to_tip = kElectricGripperTip);

// baxter_interface's neutral pose (Limb.move_to_neutral): s0 s1 e0 e1 w0 w1 w2.
JointVector baxter_neutral();

}  // namespace grconv::kin
