#include "calib/camera.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <vector>

#include "model/base/error.hpp"

namespace grconv::calib {

bool CameraIntrinsics::has_distortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

void CameraIntrinsics::validate() const {
  if (width <= 0 || height <= 0) throw Error("camera intrinsics: image size must be positive");
  if (!(fx > 0 && fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    throw Error("camera intrinsics: focal lengths must be finite and positive");
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw Error("camera intrinsics: principal point is not finite");
  for (double d : distortion)
    if (!std::isfinite(d)) throw Error("camera intrinsics: distortion coefficient is not finite");
}

Eigen::Vector3d deproject(const CameraIntrinsics& k, double u, double v, double depth) {
  if (!(depth > 0.0) || !std::isfinite(depth)) throw Error("deproject: depth must be finite and positive");
  if (!std::isfinite(u) || !std::isfinite(v)) throw Error("deproject: pixel is not finite");
  double x = (u - k.cx) / k.fx, y = (v - k.cy) / k.fy;
  if (k.has_distortion()) {
    const cv::Matx33d cam(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const std::vector<cv::Point2d> in{{u, v}};
    std::vector<cv::Point2d> out;
    const cv::Matx<double, 1, 5> dist(k.distortion.data());
    cv::undistortPoints(in, out, cam, dist, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    x = out[0].x;
    y = out[0].y;
  }
  return {x * depth, y * depth, depth};
}

Eigen::Vector2d project(const CameraIntrinsics& k, const Eigen::Vector3d& p) {
  if (!(p.z() > 0.0)) throw Error("project: point is not in front of the camera");
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const auto& d = k.distortion;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {k.fx * xd + k.cx, k.fy * yd + k.cy};
}

}  // namespace grconv::calib
