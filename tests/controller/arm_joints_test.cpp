// The controller's kinematic model at the robot interface: the layout it claims, the joint-count check before
// configure(), and the conversions between the model's joint vector and the interface's values.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "calib/kinematics/baxter.hpp"
#include "common/can_bus_files.hpp"
#include "common/loopback_dds.hpp"
#include "common/shared_data.hpp"
#include "grconv-controller/arm_joints.hpp"
#include "grconv-controller/make_robot.hpp"
#include "model/base/error.hpp"

namespace grconv::controller {
namespace {

TEST(ArmJoints, TheLayoutIsTheModelsLimbAndTheValuesRoundTrip) {
  const robot::JointLayout layout = arm_layout(kin::baxter_arm(kin::Limb::right), /*gripper=*/true);
  EXPECT_EQ(layout.arm, "right");
  EXPECT_EQ(layout.joints, (std::vector<std::string>{"right_s0", "right_s1", "right_e0", "right_e1", "right_w0",
                                                     "right_w1", "right_w2"}));
  EXPECT_TRUE(layout.gripper);
  EXPECT_FALSE(arm_layout(kin::baxter_arm(kin::Limb::left), false).gripper);

  const kin::JointVector q = (kin::JointVector() << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7).finished();
  robot::JointValues values;
  set_joints(values, q);
  ASSERT_EQ(values.size(), 7u);
  EXPECT_EQ(values[6], 0.7);
  EXPECT_EQ(joint_vector(values), q);
  values.resize(6);
  try {
    joint_vector(values);
    FAIL() << "six values taken as the model's seven joints";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("reported 6 joints, the kinematic model has 7"), std::string::npos)
        << e.what();
  }
}

// A CAN arm of three drives under the controller's seven-joint model is refused before the bus is configured,
// naming both counts; a Baxter bus without its gripper node is refused where the task claims the gripper, and
// taken where it does not (the calibration tour).
TEST(ArmJoints, ConfigureRefusesAnArmThatIsNotTheModels) {
  grconv::testing::dds_env();
  ::setenv("GRCONV_CAN_DRIVE_SIM", (std::string(GRCONV_BIN_DIR) + "/grconv-can-drive-sim").c_str(), 1);
  const dds::Participant participant;
  const kin::ArmModel model = kin::baxter_arm(kin::Limb::left);

  const grconv::testing::TempDir dir;
  const auto small = make_robot(
      "can:sim", participant,
      {kin::Limb::left, grconv::testing::write_file(dir / "three.yaml", grconv::testing::three_joint_bus_yaml())});
  try {
    configure_arm(*small, model, /*gripper=*/true);
    FAIL() << "a three-joint arm configured for a seven-joint model";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("can arm has 3 joints (x, y, yaw)"), std::string::npos) << what;
    EXPECT_NE(what.find("Baxter's left limb, has 7 (left_s0 … left_w2)"), std::string::npos) << what;
  }
  EXPECT_THROW(small->activate(), Error) << "the refused arm was configured after all";

  const auto bare =
      make_robot("can:sim", participant,
                 {kin::Limb::left,
                  grconv::testing::write_file(dir / "bare.yaml", grconv::testing::baxter_bus_without_gripper_yaml())});
  EXPECT_FALSE(bare->has_gripper());
  try {
    configure_arm(*bare, model, /*gripper=*/true);
    FAIL() << "the pick-and-place task's gripper claimed on an arm without one";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("claims a gripper, but the bus has no *_gripper node"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(configure_arm(*bare, model, /*gripper=*/false)) << "seven joints, no gripper claimed";
}

}  // namespace
}  // namespace grconv::controller
