// Time-parameterised joint trajectories and the simulated joint dynamics.
#include <gtest/gtest.h>

#include <random>

#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/joint_dynamics.hpp"
#include "calib/kinematics/trajectory.hpp"

namespace grconv::kin {
namespace {

JointVector random_joints(const ArmModel& arm, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    std::uniform_real_distribution<double> u(arm.joints[i].lower, arm.joints[i].upper);
    q[i] = u(rng);
  }
  return q;
}

// Acceptance: sampled finely, no trajectory leaves the position limits or exceeds a speed or acceleration
// limit; it starts and ends at rest exactly on its first and last waypoints and passes every waypoint.
TEST(JointTrajectory, RespectsEveryLimit) {
  const ArmModel arm = baxter_arm(Limb::left);
  std::mt19937_64 rng(7);
  for (double scale : {1.0, 0.5, 0.2}) {
    const JointLimits lim = limits_of(arm, scale, 3.0);
    for (int n = 0; n < 20; ++n) {
      std::vector<JointVector> w;
      const int count = 2 + n % 4;
      for (int k = 0; k < count; ++k) w.push_back(random_joints(arm, rng));
      w.push_back(arm.upper());  // a waypoint right on the limits
      const JointTrajectory traj = JointTrajectory::plan(w, lim);
      ASSERT_GT(traj.duration(), 0.0);
      JointVector q, qd, qdd, q_prev = JointVector::Zero(), qd_prev = JointVector::Zero();
      constexpr double dt = 1e-3;
      double peak_ratio = 0;
      for (double t = 0; t <= traj.duration() + 2 * dt; t += dt) {
        traj.sample(t, q, qd, qdd);
        for (int i = 0; i < kArmDof; ++i) {
          ASSERT_GE(q[i], lim.lower[i]) << "t " << t << " joint " << i;
          ASSERT_LE(q[i], lim.upper[i]) << "t " << t << " joint " << i;
          ASSERT_LE(std::abs(qd[i]), lim.max_speed[i]) << "t " << t << " joint " << i;
          ASSERT_LE(std::abs(qdd[i]), lim.max_accel[i] * (1 + 1e-9)) << "t " << t << " joint " << i;
          peak_ratio = std::max(peak_ratio, std::abs(qd[i]) / lim.max_speed[i]);
        }
        if (t > 0) {  // the reported velocity is the derivative of the position
          const JointVector fd = (q - q_prev) / dt;
          ASSERT_LT((fd - 0.5 * (qd + qd_prev)).cwiseAbs().maxCoeff(), 5e-3) << "t " << t;
        }
        q_prev = q;
        qd_prev = qd;
      }
      // Time-optimal for the profile: some joint gets near its speed limit on a long move.
      if (scale == 1.0 && n == 0) {
        EXPECT_GT(peak_ratio, 0.5);
      }
      traj.sample(0.0, q, qd, qdd);
      EXPECT_EQ(q, w.front());
      EXPECT_EQ(qd, JointVector::Zero());
      traj.sample(traj.duration(), q, qd, qdd);
      EXPECT_LT((q - w.back()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_EQ(qd, JointVector::Zero());
    }
  }
}

TEST(JointTrajectory, PassesThroughWaypointsInOrder) {
  const ArmModel arm = baxter_arm(Limb::right);
  const JointLimits lim = limits_of(arm, 0.5, 2.0);
  std::vector<JointVector> w{baxter_neutral(), JointVector::Zero(), baxter_neutral()};
  w[1][3] = 0.3;
  const JointTrajectory traj = JointTrajectory::plan(w, lim);
  // Every segment stops at its waypoint: find the time the middle one is reached.
  const size_t at_start = traj.next_waypoint(0.0);
  EXPECT_EQ(at_start, 1u);
  EXPECT_EQ(traj.next_waypoint(traj.duration() + 1.0), w.size());
  JointVector q;
  bool visited = false;
  for (double t = 0; t <= traj.duration(); t += 1e-3) {
    traj.sample(t, q);
    visited = visited || (q - w[1]).cwiseAbs().maxCoeff() < 1e-6;
  }
  EXPECT_TRUE(visited);
}

TEST(JointTrajectory, RejectsBadInput) {
  const ArmModel arm = baxter_arm(Limb::left);
  const JointLimits lim = limits_of(arm);
  EXPECT_THROW(JointTrajectory::plan({}, lim), std::exception);
  JointVector outside = baxter_neutral();
  outside[1] = 1.5;  // s1 upper limit is 1.047
  EXPECT_THROW(JointTrajectory::plan({baxter_neutral(), outside}, lim), std::exception);
  JointVector nan = baxter_neutral();
  nan[0] = std::nan("");
  EXPECT_THROW(JointTrajectory::plan({baxter_neutral(), nan}, lim), std::exception);
  EXPECT_THROW(limits_of(arm, 1.5), std::exception);
  EXPECT_THROW(limits_of(arm, 0.5, 0.0), std::exception);
  // A single waypoint (or repeated ones) is a zero-length trajectory.
  const JointTrajectory still = JointTrajectory::plan({baxter_neutral(), baxter_neutral()}, lim);
  EXPECT_EQ(still.duration(), 0.0);
  JointVector q;
  still.sample(1.0, q);
  EXPECT_EQ(q, baxter_neutral());
}

TEST(FirstOrderJoints, FollowsWithTimeConstantAndSpeedLimit) {
  const ArmModel arm = baxter_arm(Limb::left);
  const JointVector start = baxter_neutral();
  FirstOrderJoints joints(arm, 0.05, start);
  JointVector target = start;
  target[6] += 0.01;  // small: unsaturated, pure exponential
  joints.set_target(target);
  joints.step(0.05);
  EXPECT_NEAR(joints.position()[6] - start[6], 0.01 * (1 - std::exp(-1.0)), 1e-12);
  // A big step saturates at the joint's speed limit (2 rad/s for e0).
  FirstOrderJoints fast(arm, 0.05, start);
  JointVector far = start;
  far[2] += 2.0;
  fast.set_target(far);
  for (int k = 0; k < 150; ++k) {
    fast.step(0.01);
    ASSERT_LE(std::abs(fast.velocity()[2]), arm.joints[2].max_speed * (1 + 1e-12));
  }
  // 2 rad at 2 rad/s: saturated for 1 s − τ, then the exponential tail.
  EXPECT_NEAR(fast.position()[2], far[2], 1e-3);
  // Commands beyond the limits are clamped; positions never leave them.
  JointVector beyond = start;
  beyond[1] = 5.0;
  fast.set_target(beyond);
  for (int k = 0; k < 300; ++k) {
    fast.step(0.01);
    ASSERT_LE(fast.position()[1], arm.joints[1].upper);
  }
  EXPECT_NEAR(fast.position()[1], arm.joints[1].upper, 1e-9);
  JointVector nan = start;
  nan[0] = std::nan("");
  EXPECT_THROW(fast.set_target(nan), std::exception);
}

TEST(SimulatedGripper, MovesAtItsRate) {
  SimulatedGripper g(200.0, 100.0);
  g.command(0.0);
  g.step(0.25);
  EXPECT_DOUBLE_EQ(g.position(), 50.0);
  EXPECT_TRUE(g.moving());
  g.step(1.0);
  EXPECT_DOUBLE_EQ(g.position(), 0.0);
  EXPECT_FALSE(g.moving());
  g.command(150.0);
  EXPECT_DOUBLE_EQ(g.target(), 100.0);
  EXPECT_THROW(g.command(std::nan("")), std::exception);
}

}  // namespace
}  // namespace grconv::kin
