// Baxter kinematics: the URDF data, forward kinematics, the Jacobian and inverse kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/inverse.hpp"

namespace grconv::kin {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

JointVector random_joints(const ArmModel& arm, std::mt19937_64& rng, double margin_fraction) {
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    const double span = arm.joints[i].upper - arm.joints[i].lower;
    std::uniform_real_distribution<double> u(arm.joints[i].lower + margin_fraction * span,
                                             arm.joints[i].upper - margin_fraction * span);
    q[i] = u(rng);
  }
  return q;
}

TEST(BaxterModel, LimitsAndNamesFollowTheDesign) {
  const ArmModel left = baxter_arm(Limb::left);
  EXPECT_EQ(left.joint_name(0), "left_s0");
  EXPECT_EQ(left.joint_name(6), "left_w2");
  EXPECT_EQ(baxter_arm(Limb::right).joint_name(3), "right_e1");
  const double lower[] = {-1.7016, -2.147, -3.0541, -0.05, -3.059, -1.5707, -3.059};
  const double upper[] = {1.7016, 1.047, 3.0541, 2.618, 3.059, 2.094, 3.059};
  const double speed[] = {2.0, 2.0, 2.0, 2.0, 4.0, 4.0, 4.0};
  for (int i = 0; i < kArmDof; ++i) {
    EXPECT_EQ(left.joints[i].lower, lower[i]) << i;
    EXPECT_EQ(left.joints[i].upper, upper[i]) << i;
    EXPECT_EQ(left.joints[i].max_speed, speed[i]) << i;
  }
  EXPECT_TRUE(left.within_limits(baxter_neutral()));
  EXPECT_THROW(parse_limb("middle"), std::exception);
}

// At q = 0 every Baxter link lies along the arm mount's direction (45° off the base x axis) except the
// elbow's and wrist's side offsets (0.069 m and 0.01 m), which point down: the straight-arm length is the
// sum of the link offsets.
TEST(ForwardKinematics, StraightArmAtZero) {
  for (Limb limb : {Limb::left, Limb::right}) {
    const ArmModel arm = baxter_arm(limb);
    const Eigen::Isometry3d t = forward_kinematics(arm, JointVector::Zero());
    const double side = limb == Limb::left ? 1.0 : -1.0;
    const double along = 0.055695 + 0.069 + 0.102 + 0.26242 + 0.10359 + 0.2707 + 0.115975 + 0.11355 +
                         kElectricGripperTip;
    const double z = 0.118588 + 0.011038 + 0.27035 - 0.069 - 0.01;
    const Eigen::Vector3d expected(0.024645 + along * std::cos(0.7854), side * (0.219645 + along * std::sin(0.7854)),
                                   z);
    EXPECT_LT((t.translation() - expected).norm(), 1e-9) << t.translation().transpose();
    // The tool points along the arm.
    EXPECT_NEAR(t.linear().col(2).dot(Eigen::Vector3d(std::cos(0.7854), side * std::sin(0.7854), 0.0)), 1.0, 1e-9);
  }
}

// The limbs mirror each other in the base x–z plane: negating the twist joints of a left configuration
// gives the right arm's mirrored pose.
TEST(ForwardKinematics, LimbsAreMirrorImages) {
  const ArmModel left = baxter_arm(Limb::left), right = baxter_arm(Limb::right);
  std::mt19937_64 rng(3);
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (int n = 0; n < 50; ++n) {
    const JointVector q = random_joints(left, rng, 0.0);
    JointVector qr = q;
    for (int i : {0, 2, 4, 6}) qr[i] = -q[i];
    const Eigen::Isometry3d tl = forward_kinematics(left, q), tr = forward_kinematics(right, qr);
    EXPECT_LT((mirror * tl.translation() - tr.translation()).norm(), 1e-9);
    // Mirroring maps a frame's axes to (M x, −M y, M z) to stay right-handed.
    const Eigen::Matrix3d rl = mirror * tl.linear() * Eigen::Vector3d(1, -1, 1).asDiagonal();
    EXPECT_LT((rl - tr.linear()).norm(), 1e-9);
  }
}

TEST(ForwardKinematics, NeutralPoseHoldsTheGripperDownInFrontOfTheLimb) {
  const Eigen::Isometry3d t = forward_kinematics(baxter_arm(Limb::left), baxter_neutral());
  EXPECT_NEAR(t.translation().x(), 0.646, 0.005);
  EXPECT_NEAR(t.translation().y(), 0.841, 0.005);
  EXPECT_NEAR(t.translation().z(), 0.063, 0.005);
  EXPECT_LT(t.linear().col(2).z(), -0.99);  // tool z axis points down
}

TEST(Jacobian, MatchesFiniteDifferencesOfForwardKinematics) {
  const ArmModel arm = baxter_arm(Limb::right);
  std::mt19937_64 rng(11);
  constexpr double h = 1e-6;
  for (int n = 0; n < 20; ++n) {
    const JointVector q = random_joints(arm, rng, 0.05);
    const Jacobian j = jacobian(arm, q);
    const Eigen::Isometry3d t0 = forward_kinematics(arm, q);
    for (int i = 0; i < kArmDof; ++i) {
      JointVector qh = q;
      qh[i] += h;
      const Eigen::Isometry3d t1 = forward_kinematics(arm, qh);
      const Eigen::Vector3d v = (t1.translation() - t0.translation()) / h;
      const Eigen::Vector3d w = rotation_error(t0.linear(), t1.linear()) / h;
      EXPECT_LT((v - j.block<3, 1>(0, i)).norm(), 1e-5) << "joint " << i;
      EXPECT_LT((w - j.block<3, 1>(3, i)).norm(), 1e-5) << "joint " << i;
    }
  }
}

// Acceptance: random reachable poses (FK of random in-limit joints) are solved from the neutral seed to
// ≤ 1 mm and ≤ 0.5°, and every solution is inside the joint limits.
TEST(InverseKinematics, SolvesRandomReachablePoses) {
  for (Limb limb : {Limb::left, Limb::right}) {
    const ArmModel arm = baxter_arm(limb);
    std::mt19937_64 rng(limb == Limb::left ? 21 : 22);
    int solved = 0;
    double worst_mm = 0, worst_deg = 0;
    constexpr int kPoses = 150;
    for (int n = 0; n < kPoses; ++n) {
      const JointVector truth = random_joints(arm, rng, 0.02);
      const Eigen::Isometry3d target = forward_kinematics(arm, truth);
      const IkResult r = solve_ik(arm, target, baxter_neutral());
      ASSERT_TRUE(r.ok) << "pose " << n << ": " << r.reason;
      ASSERT_TRUE(arm.within_limits(r.q));
      const Eigen::Isometry3d got = forward_kinematics(arm, r.q);
      const double mm = (got.translation() - target.translation()).norm() * 1e3;
      const double deg = rotation_angle(got.linear(), target.linear()) / kDeg;
      worst_mm = std::max(worst_mm, mm);
      worst_deg = std::max(worst_deg, deg);
      solved += mm <= 1.0 && deg <= 0.5;
    }
    EXPECT_EQ(solved, kPoses);
    EXPECT_LE(worst_mm, 1.0);
    EXPECT_LE(worst_deg, 0.5);
    std::printf("[ limb %s ] %d/%d poses, worst %.4f mm %.4f deg\n", std::string(limb_name(limb)).c_str(), solved,
                kPoses, worst_mm, worst_deg);
  }
}

// Top-down grasp poses over the demo table are what the controller asks for: all must solve.
TEST(InverseKinematics, SolvesTopDownPosesOverTheTable) {
  const ArmModel arm = baxter_arm(Limb::left);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(0.50, 0.80), uy(0.0, 0.35), uz(-0.19, 0.0), uyaw(-3.14, 3.14);
  for (int n = 0; n < 60; ++n) {
    Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
    target.linear() = (Eigen::AngleAxisd(uyaw(rng), Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
    target.translation() = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
    const IkResult r = solve_ik(arm, target, baxter_neutral());
    ASSERT_TRUE(r.ok) << target.translation().transpose() << ": " << r.reason;
    EXPECT_LE(r.position_error, 1e-3);
    EXPECT_LE(r.orientation_error, 0.5 * kDeg);
  }
}

TEST(InverseKinematics, RefusesPosesOutsideTheWorkspace) {
  const ArmModel arm = baxter_arm(Limb::left);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(2.0, 0.5, 0.0);
  const IkResult r = solve_ik(arm, far, baxter_neutral());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("outside the workspace"), std::string::npos) << r.reason;
  EXPECT_EQ(r.seeds_tried, 0);  // refused before iterating

  // Within reach by distance, but with the tool turned back towards the shoulder: no solution.
  Eigen::Isometry3d back = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d dir(std::cos(0.7854), std::sin(0.7854), 0.0);
  back.translation() = Eigen::Vector3d(0.024645, 0.219645, 0.40) + 1.2 * dir;
  back.linear() = Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d(-dir.y(), dir.x(), 0)).toRotationMatrix();
  ASSERT_NEAR(back.linear().col(2).dot(-dir), 1.0, 1e-9);
  const IkResult r2 = solve_ik(arm, back, baxter_neutral());
  EXPECT_FALSE(r2.ok);
  EXPECT_NE(r2.reason.find("no joint solution"), std::string::npos) << r2.reason;
  EXPECT_TRUE(arm.within_limits(r2.q));

  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = std::nan("");
  EXPECT_FALSE(solve_ik(arm, nan, baxter_neutral()).ok);
}

TEST(InverseKinematics, StaysCloseToTheSeedForSmallMoves) {
  const ArmModel arm = baxter_arm(Limb::left);
  const JointVector q0 = baxter_neutral();
  Eigen::Isometry3d target = forward_kinematics(arm, q0);
  target.translation() += Eigen::Vector3d(0.0, 0.0, -0.02);
  const IkResult r = solve_ik(arm, target, q0);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.seeds_tried, 1);
  EXPECT_LT((r.q - q0).cwiseAbs().maxCoeff(), 0.1);
}

}  // namespace
}  // namespace grconv::kin
