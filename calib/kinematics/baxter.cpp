#include "calib/kinematics/baxter.hpp"

#include <cmath>

namespace grconv::kin {
namespace {

constexpr double kHalfPi = 1.57079632679;  // as written in the URDF

// Joint origins and axes: RethinkRobotics/baxter_common release 1.2.0,
// baxter_description/urdf/baxter_base/baxter_base.urdf.xacro (identical in baxter.urdf), joints
// <limb>_s0 … <limb>_w2. Both limbs share these values; only the arm mount differs.
// Position limits: docs/contract.md, "Robot" (the URDF's, rounded inwards: s0 ±1.70168 → ±1.7016, e0 ±3.05418 →
// ±3.0541). Speed limits: docs/contract.md, "Robot", 2.0 rad/s for shoulder and elbow, 4.0 rad/s for the wrist.
struct JointRow {
  const char* name;
  double x, y, z, roll, pitch, yaw;
  double lower, upper, speed;
};
constexpr JointRow kJoints[kArmDof] = {
    {"s0", 0.055695, 0.0, 0.011038, 0.0, 0.0, 0.0, -1.7016, 1.7016, 2.0},
    {"s1", 0.069, 0.0, 0.27035, -kHalfPi, 0.0, 0.0, -2.147, 1.047, 2.0},
    {"e0", 0.102, 0.0, 0.0, kHalfPi, 0.0, kHalfPi, -3.0541, 3.0541, 2.0},
    {"e1", 0.069, 0.0, 0.26242, -kHalfPi, -kHalfPi, 0.0, -0.05, 2.618, 2.0},
    {"w0", 0.10359, 0.0, 0.0, kHalfPi, 0.0, kHalfPi, -3.059, 3.059, 4.0},
    {"w1", 0.01, 0.0, 0.2707, -kHalfPi, -kHalfPi, 0.0, -1.5707, 2.094, 4.0},
    {"w2", 0.115975, 0.0, 0.0, kHalfPi, 0.0, kHalfPi, -3.059, 3.059, 4.0},
};
// Every arm joint turns about its frame's z axis (<axis xyz="0 0 1"/>).

// <limb>_torso_arm_mount (parent torso; base → torso is the identity joint torso_t0):
//   left  xyz (0.024645,  0.219645, 0.118588) rpy (0, 0,  0.7854)
//   right xyz (0.024645, -0.219645, 0.118588) rpy (0, 0, -0.7854)
constexpr double kMountX = 0.024645, kMountY = 0.219645, kMountZ = 0.118588, kMountYaw = 0.7854;
// <limb>_hand: xyz (0, 0, 0.11355) from <limb>_wrist, no rotation; gripper base and tip continue along z.
constexpr double kWristToHand = 0.11355;

}  // namespace

ArmModel baxter_arm(Limb limb, double hand_to_tip) {
  const double side = limb == Limb::left ? 1.0 : -1.0;
  ArmModel arm;
  arm.limb = limb;
  arm.base_to_mount = urdf_origin({kMountX, side * kMountY, kMountZ}, {0.0, 0.0, side * kMountYaw});
  for (int i = 0; i < kArmDof; ++i) {
    const JointRow& r = kJoints[i];
    arm.joints[i] = RevoluteJoint{r.name,  {r.x, r.y, r.z}, {r.roll, r.pitch, r.yaw}, Eigen::Vector3d::UnitZ(), r.lower,
                                  r.upper, r.speed};
    arm.origins[i] = urdf_origin(arm.joints[i].xyz, arm.joints[i].rpy);
  }
  arm.flange_to_tool = Eigen::Isometry3d::Identity();
  arm.flange_to_tool.translation() = Eigen::Vector3d(0.0, 0.0, kWristToHand + hand_to_tip);
  return arm;
}

JointVector baxter_neutral() {
  JointVector q;
  q << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  return q;
}

}  // namespace grconv::kin
