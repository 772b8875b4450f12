#include "calib/frames.hpp"

#include <cmath>
#include <numbers>

#include "model/base/error.hpp"

namespace grconv::calib {

double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi;
  a = std::fmod(a + pi, 2.0 * pi);
  if (a <= 0.0) a += 2.0 * pi;
  return a - pi;
}

double closing_axis_yaw(const Eigen::Isometry3d& base_T_camera, const Eigen::Vector3d& p_camera, double angle) {
  if (!p_camera.allFinite() || !std::isfinite(angle)) throw Error("grasp axis: point or angle is not finite");
  const Eigen::Vector3d image_dir(std::cos(angle), -std::sin(angle), 0.0);
  const Eigen::Vector3d normal = base_T_camera.linear() * p_camera.cross(image_dir);  // plane of ray and axis
  const Eigen::Vector3d axis = normal.cross(Eigen::Vector3d::UnitZ());
  if (axis.norm() < 1e-9 * normal.norm() || normal.norm() == 0.0)
    throw Error("grasp axis: the camera sees the grasp plane edge-on");
  return std::atan2(axis.y(), axis.x());
}

Eigen::Isometry3d top_down_pose(const Eigen::Vector3d& position, double yaw) {
  const Eigen::Vector3d y(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d z(0.0, 0.0, -1.0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = y.cross(z);
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = position;
  return t;
}

double nearest_equivalent_yaw(double yaw, double reference) {
  constexpr double pi = std::numbers::pi;
  double d = wrap_angle(yaw - reference);
  if (d > pi / 2) d -= pi;
  if (d <= -pi / 2) d += pi;
  return reference + d;
}

}  // namespace grconv::calib
