#pragma once
// A pinhole camera with OpenCV's 5-coefficient distortion (k1 k2 p1 p2 k3): projection and deprojection
// of pixel + depth into the camera's optical frame (x right, y down, z forward; metres).
#include <Eigen/Core>

#include <array>

namespace grconv::calib {

struct CameraIntrinsics {
  int width = 0, height = 0;              // px
  double fx = 0, fy = 0, cx = 0, cy = 0;  // px
  std::array<double, 5> distortion{};     // k1 k2 p1 p2 k3 (OpenCV order)

  bool has_distortion() const;
  // Throws grconv::Error when the size or focal lengths are not positive or a value is not finite.
  void validate() const;
};

// Pixel (u, v) with depth z (m, along the optical axis) → point in the camera frame. Removes the lens
// distortion first when there is any. Throws grconv::Error when the depth is not finite and positive.
Eigen::Vector3d deproject(const CameraIntrinsics& k, double u, double v, double depth);
// Camera-frame point → pixel, with distortion. Throws grconv::Error for a point at or behind the camera.
Eigen::Vector2d project(const CameraIntrinsics& k, const Eigen::Vector3d& p);

}  // namespace grconv::calib
