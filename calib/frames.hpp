#pragma once
// Frames for grasping with a fixed camera: camera → robot base (the hand-eye result), the gripper's closing
// axis from the image angle, and the top-down tool pose ("approach from above").
#include <Eigen/Geometry>

namespace grconv::calib {

// The closing axis of a grasp seen at camera-frame point `p_camera` with image angle `angle` (rad,
// anti-clockwise on screen, image y down: the axis runs along pixel direction (cos θ, −sin θ)), laid on the
// horizontal plane of the base frame through that point: the intersection of that plane with the plane
// spanned by the viewing ray and the image direction (exact for square pixels). Returns the yaw (rad) of
// that axis about the base z axis, in (−π, π]. Throws grconv::Error when the view is edge-on.
double closing_axis_yaw(const Eigen::Isometry3d& base_T_camera, const Eigen::Vector3d& p_camera, double angle);

// A tool pose pointing straight down (tool z = −base z) with the closing axis (tool y, the direction the
// fingers move) at `yaw` about base z.
Eigen::Isometry3d top_down_pose(const Eigen::Vector3d& position, double yaw);

// The yaw of a two-finger grasp is defined modulo π: the representative of `yaw` nearest to `reference`.
double nearest_equivalent_yaw(double yaw, double reference);

// Wraps an angle into (−π, π].
double wrap_angle(double a);

}  // namespace grconv::calib
