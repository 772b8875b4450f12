// Frames: the top-down tool pose and the gripper's closing axis from the image angle.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "calib/frames.hpp"
#include "calib/task/demo_scene.hpp"
#include "model/base/scene_camera.hpp"

namespace grconv::calib {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Frames, TopDownPoseIsARotationPointingDown) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.0}) {
    const Eigen::Isometry3d t = top_down_pose({0.1, 0.2, 0.3}, yaw);
    EXPECT_LT((t.linear().transpose() * t.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-12);
    EXPECT_LT((t.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
    EXPECT_NEAR(std::atan2(t.linear()(1, 1), t.linear()(0, 1)), wrap_angle(yaw), 1e-12);
    EXPECT_EQ(t.translation(), Eigen::Vector3d(0.1, 0.2, 0.3));
  }
  // The reference's "gripper pointing down" quaternion (x, y, z, w) = (1, 0, 0, 0) is yaw −π/2 here.
  const Eigen::Matrix3d ref = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();
  EXPECT_LT((top_down_pose({0, 0, 0}, -kPi / 2).linear() - ref).norm(), 1e-12);
}

TEST(Frames, AngleHelpers) {
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5 - 4 * kPi), 0.5, 1e-12);
  EXPECT_NEAR(nearest_equivalent_yaw(3.0, 0.0), 3.0 - kPi, 1e-12);
  EXPECT_NEAR(nearest_equivalent_yaw(-1.0, 2.0), -1.0 + kPi, 1e-12);
  EXPECT_NEAR(nearest_equivalent_yaw(0.2, 0.0), 0.2, 1e-12);
}

// The closing axis laid on the table must project back onto the image along the grasp's angle: for the
// demo's tilted camera, a short step along the axis from the grasp point moves the pixel along
// (cos θ, −sin θ), modulo π.
TEST(Frames, ClosingAxisProjectsBackToTheImageAngle) {
  const synth::SceneCamera cam;
  const Eigen::Isometry3d base_T_camera = task::demo_base_T_camera();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> uu(60, 580), uv(60, 420), uz(0.6, 0.8), ua(-kPi / 2, kPi / 2);
  for (int n = 0; n < 200; ++n) {
    const double theta = ua(rng);
    const Eigen::Vector3d p_cam = cam.deproject(uu(rng), uv(rng), uz(rng));
    const double yaw = closing_axis_yaw(base_T_camera, p_cam, theta);
    const Eigen::Vector3d p_base = base_T_camera * p_cam;
    const Eigen::Vector3d step = p_base + 0.01 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
    const Eigen::Vector2d a = cam.project(p_cam), b = cam.project(base_T_camera.inverse() * step);
    const double image_angle = std::atan2(-(b.y() - a.y()), b.x() - a.x());
    const double diff = std::abs(wrap_angle(2 * (image_angle - theta))) / 2;  // modulo π
    EXPECT_LT(diff, 1e-9) << "theta " << theta;
  }
  // Straight down with image right = −base y: θ = 0 closes along base y.
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.linear().col(0) = Eigen::Vector3d(0, -1, 0);
  down.linear().col(1) = Eigen::Vector3d(-1, 0, 0);
  down.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  const double yaw0 = closing_axis_yaw(down, {0.05, -0.02, 0.7}, 0.0);
  EXPECT_NEAR(std::abs(std::sin(yaw0)), 1.0, 1e-9);
  EXPECT_THROW(closing_axis_yaw(down, {std::nan(""), 0, 1}, 0.0), std::exception);
}

TEST(DemoScene, CameraLooksDownAtTheTableInFrontOfTheRobot) {
  const Eigen::Isometry3d t = task::demo_base_T_camera();
  EXPECT_NEAR(t.translation().z(), -0.20 + 0.70, 1e-9);  // 0.70 m above the table
  EXPECT_LT(t.linear().col(2).z(), -0.9);                // optical axis mostly down
  EXPECT_GT(t.linear().col(2).x(), 0.1);                 // tilted forward, away from the robot
  // The image centre's ray meets the table at the demo table's origin.
  const Eigen::Vector3d dir = t.linear().col(2);
  const double s = (-0.20 - t.translation().z()) / dir.z();
  const Eigen::Vector3d hit = t.translation() + s * dir;
  EXPECT_LT((hit - Eigen::Vector3d(0.65, 0.15, -0.20)).norm(), 1e-9);
}

}  // namespace
}  // namespace grconv::calib
