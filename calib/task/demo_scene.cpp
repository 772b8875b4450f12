#include "calib/task/demo_scene.hpp"

namespace grconv::task {

Eigen::Isometry3d demo_base_T_table() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Table x = −base y (image right is the robot's right), table y = base x (away from the robot), z up.
  t.linear() << 0, 1, 0,  //
      -1, 0, 0,           //
      0, 0, 1;
  t.translation() = Eigen::Vector3d(0.65, 0.15, -0.20);
  return t;
}

Eigen::Isometry3d base_T_camera_of(const synth::SceneCamera& camera, const Eigen::Isometry3d& base_T_table) {
  Eigen::Isometry3d table_T_camera;
  table_T_camera.matrix() = camera.world_from_camera();
  return base_T_table * table_T_camera;
}

Eigen::Isometry3d demo_base_T_camera() { return base_T_camera_of(synth::SceneCamera{}, demo_base_T_table()); }

}  // namespace grconv::task
