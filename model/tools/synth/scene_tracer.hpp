#pragma once
// Ray queries against one synthetic scene: camera rays through a pixel (nearest surface: object part,
// table top, backdrop or floor) and occlusion tests for shadow rays. Each part's image bounding box is computed
// once, so a camera ray only tests the parts that can cover its pixel.
#include <vector>

#include <Eigen/Core>

#include "model/base/scene_camera.hpp"
#include "model/tools/synth/scene_generator.hpp"

namespace grconv::synth {

inline constexpr int kSurfaceTable = -1, kSurfaceFloor = -2, kSurfaceNone = -3, kSurfaceBackdrop = -4;

struct SurfaceHit {
  double t = 0;            // camera z of the hit (camera rays have unit z in the camera frame)
  Eigen::Vector3d point;   // world
  Eigen::Vector3d normal;  // world, unit, facing the ray origin's side
  int object = kSurfaceNone, part = -1;
};

class SceneTracer {
 public:
  SceneTracer(const SyntheticScene& scene, const SceneCamera& camera);

  const Eigen::Vector3d& camera_centre() const { return centre_; }
  const Eigen::Matrix3d& camera_rotation() const { return rotation_; }  // world_from_camera

  // Nearest surface along the camera ray through pixel (u, v) (column, row; may be fractional).
  SurfaceHit trace_pixel(double u, double v) const;

  // Does any object part block `from + t·dir` for t in (0, t_max)? (Table, backdrop and floor cast no shadows.)
  bool occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& dir, double t_max) const;

 private:
  struct PartRef {
    const Part* part;
    int object, index;
    double u0, u1, v0, v1;  // image bounding box
    Eigen::Vector3d sphere_centre;
    double sphere_radius;
  };
  const SyntheticScene& scene_;
  const SceneCamera& camera_;
  Eigen::Vector3d centre_;
  Eigen::Matrix3d rotation_;
  std::vector<PartRef> parts_;
};

}  // namespace grconv::synth
