// Depth registered to colour (drivers/camera/depth_alignment.hpp) on a synthetic depth image projected through
// known extrinsics.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/camera/depth_alignment.hpp"
#include "model/base/error.hpp"

namespace grconv::camera {
namespace {

calib::CameraIntrinsics pinhole(int w, int h, double f) {
  calib::CameraIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = k.fy = f;
  k.cx = (w - 1) / 2.0;
  k.cy = (h - 1) / 2.0;
  return k;
}

// A wall 1.0 m in front of the depth camera with a box 0.75 m away over columns [60, 100), rows [40, 80).
cv::Mat wall_and_box(int w, int h) {
  cv::Mat depth(h, w, CV_16UC1, cv::Scalar(1000));
  depth(cv::Rect(60, 40, 40, 40)).setTo(750);
  return depth;
}

TEST(DepthAlignment, IdentityExtrinsicsAndEqualCamerasKeepThePixels) {
  DepthToColour c{pinhole(160, 120, 150), pinhole(160, 120, 150), Eigen::Isometry3d::Identity(), 0.001};
  cv::Mat aligned;
  align_depth_to_colour(wall_and_box(160, 120), c, aligned);
  ASSERT_EQ(aligned.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(aligned.at<float>(10, 10), 1.0f);
  EXPECT_FLOAT_EQ(aligned.at<float>(60, 80), 0.75f);
}

TEST(DepthAlignment, ABaselineShiftsEachSurfaceByItsDisparityAndTheNearestWins) {
  // The colour camera sits 40 mm to the left of depth: a point moves +x by 0.04 m in the colour frame, i.e.
  // f·0.04/z pixels to the right: 6 px for the wall, 8 px for the box.
  Eigen::Isometry3d colour_T_depth = Eigen::Isometry3d::Identity();
  colour_T_depth.translation() = Eigen::Vector3d(0.04, 0, 0);
  DepthToColour c{pinhole(160, 120, 150), pinhole(160, 120, 150), colour_T_depth, 0.001};
  cv::Mat aligned;
  align_depth_to_colour(wall_and_box(160, 120), c, aligned);
  EXPECT_FLOAT_EQ(aligned.at<float>(10, 26), 1.0f);   // wall pixel u = 20
  EXPECT_FLOAT_EQ(aligned.at<float>(60, 78), 0.75f);  // box pixel u = 70
  // The box's right edge (u = 99 → 107) and the wall's u = 101 (→ 107) land on one pixel: the nearer box wins.
  EXPECT_FLOAT_EQ(aligned.at<float>(60, 107), 0.75f);
  EXPECT_FLOAT_EQ(aligned.at<float>(60, 106), 0.75f);
  // Left of the box, the wall behind it that the depth camera could not see: no depth (wall u = 59 → 65, box
  // u = 60 → 68), not made-up depth.
  EXPECT_EQ(aligned.at<float>(60, 66), 0.f);
  EXPECT_EQ(aligned.at<float>(60, 67), 0.f);
  EXPECT_FLOAT_EQ(aligned.at<float>(60, 65), 1.0f);
  // The first 6 columns see no depth pixel at all.
  EXPECT_EQ(aligned.at<float>(10, 3), 0.f);
}

TEST(DepthAlignment, RotationAndOtherColourIntrinsicsFollowTheProjection) {
  Eigen::Isometry3d colour_T_depth = Eigen::Isometry3d::Identity();
  colour_T_depth.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix();
  colour_T_depth.translation() = Eigen::Vector3d(0.015, -0.002, 0.001);
  calib::CameraIntrinsics colour = pinhole(320, 240, 310);
  colour.distortion = {0.05, -0.01, 0.001, 0.0005, 0};
  const DepthToColour c{pinhole(160, 120, 150), colour, colour_T_depth, 0.001};
  const cv::Mat depth = wall_and_box(160, 120);
  cv::Mat aligned;
  align_depth_to_colour(depth, c, aligned);
  EXPECT_EQ(aligned.size(), cv::Size(320, 240));
  // Pixels well inside the wall or the box (no neighbour of another depth hides them) carry their depth there.
  for (const auto& [u, v] : {std::pair{20, 20}, std::pair{130, 100}, std::pair{80, 60}, std::pair{70, 50}}) {
    const double z = depth.at<uint16_t>(v, u) * 0.001;
    const Eigen::Vector3d p = colour_T_depth * Eigen::Vector3d((u - 79.5) / 150 * z, (v - 59.5) / 150 * z, z);
    const Eigen::Vector2d px = calib::project(colour, p);
    EXPECT_NEAR(aligned.at<float>(int(std::lround(px.y())), int(std::lround(px.x()))), p.z(), 1e-6)
        << "depth pixel " << u << "," << v;
  }
  // A 2x upsampled colour camera leaves holes between the projected depth pixels: 0, not made-up depth.
  int holes = 0;
  for (int r = 0; r < aligned.rows; ++r)
    for (int k = 0; k < aligned.cols; ++k) holes += aligned.at<float>(r, k) == 0.f;
  EXPECT_GT(holes, 0);
}

TEST(DepthAlignment, RefusesMismatchedInput) {
  const DepthToColour c{pinhole(160, 120, 150), pinhole(160, 120, 150), Eigen::Isometry3d::Identity(), 0.001};
  cv::Mat aligned;
  EXPECT_THROW(align_depth_to_colour(cv::Mat(100, 100, CV_16UC1, cv::Scalar(0)), c, aligned), Error);
  EXPECT_THROW(align_depth_to_colour(cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)), c, aligned), Error);
}

}  // namespace
}  // namespace grconv::camera
