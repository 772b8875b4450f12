#include "grconv-controller/camera_grasps.hpp"

namespace grconv::msg {

void to_camera_grasps(const GraspArray& array, std::vector<task::CameraGrasp>& out) {
  out.clear();
  for (const Grasp& g : array.grasps) {
    task::CameraGrasp c;
    c.u = g.u;
    c.v = g.v;
    c.angle = g.angle;
    c.quality = g.quality;
    c.p_camera = Eigen::Vector3d(g.x, g.y, g.z);
    c.depth_valid = g.depth_valid;
    out.push_back(c);
  }
}

}  // namespace grconv::msg
