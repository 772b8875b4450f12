#include "model/tools/synth/scene_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grconv::synth {

SceneTracer::SceneTracer(const SyntheticScene& scene, const SceneCamera& camera) : scene_(scene), camera_(camera) {
  const Eigen::Matrix4d w = camera.world_from_camera();
  rotation_ = w.topLeftCorner<3, 3>();
  centre_ = w.topRightCorner<3, 1>();
  const Eigen::Matrix4d c = camera.camera_from_world();
  for (size_t o = 0; o < scene.objects.size(); ++o)
    for (size_t p = 0; p < scene.objects[o].parts.size(); ++p) {
      const Part& part = scene.objects[o].parts[p];
      PartRef ref{&part, int(o), int(p), 1e9, -1e9, 1e9, -1e9, Eigen::Vector3d::Zero(), 0.0};
      const auto corners = part_bounding_corners(part);
      for (const auto& corner : corners) {
        const Eigen::Vector3d pc = c.topLeftCorner<3, 3>() * corner + c.topRightCorner<3, 1>();
        const Eigen::Vector2d px = camera.project(pc);
        ref.u0 = std::min(ref.u0, px.x() - 2);
        ref.u1 = std::max(ref.u1, px.x() + 2);
        ref.v0 = std::min(ref.v0, px.y() - 2);
        ref.v1 = std::max(ref.v1, px.y() + 2);
        ref.sphere_centre += corner / 8.0;
      }
      for (const auto& corner : corners)
        ref.sphere_radius = std::max(ref.sphere_radius, (corner - ref.sphere_centre).norm());
      parts_.push_back(ref);
    }
}

SurfaceHit SceneTracer::trace_pixel(double u, double v) const {
  const Eigen::Vector3d dir = rotation_ *
                              Eigen::Vector3d((u - camera_.cx) / camera_.fx, (v - camera_.cy) / camera_.fy, 1.0);
  const Ray ray{centre_, dir};
  SurfaceHit best;
  best.t = std::numeric_limits<double>::infinity();
  for (const auto& ref : parts_) {
    if (u < ref.u0 || u > ref.u1 || v < ref.v0 || v > ref.v1) continue;
    PartHit hit;
    if (intersect_part(*ref.part, ray, 1e-6, best.t, hit)) {
      best.t = hit.t;
      best.normal = hit.normal;
      best.object = ref.object;
      best.part = ref.index;
    }
  }
  const auto& a = scene_.appearance;
  if (dir.z() < 0) {
    const double t_table = -centre_.z() / dir.z();
    const Eigen::Vector3d on_table = centre_ + t_table * dir;
    const bool on_top = on_table.x() >= a.table_x0 && on_table.x() <= a.table_x1 && on_table.y() >= a.table_y0 &&
                        on_table.y() <= a.table_y1;
    if (on_top && t_table < best.t) {
      best.t = t_table;
      best.normal = Eigen::Vector3d::UnitZ();
      best.object = kSurfaceTable;
      best.part = -1;
    } else if (!on_top) {
      const double t_floor = (a.floor_z - centre_.z()) / dir.z();
      if (t_floor < best.t) {
        best.t = t_floor;
        best.normal = Eigen::Vector3d::UnitZ();
        best.object = kSurfaceFloor;
        best.part = -1;
      }
    }
  }
  if (dir.y() > 0 && std::isfinite(a.backdrop_y)) {
    const double t_back = (a.backdrop_y - centre_.y()) / dir.y();
    const Eigen::Vector3d on_back = centre_ + t_back * dir;
    if (t_back > 0 && t_back < best.t && on_back.x() >= a.backdrop_x0 && on_back.x() <= a.backdrop_x1 &&
        on_back.z() >= a.floor_z && on_back.z() <= a.backdrop_top) {
      best.t = t_back;
      best.normal = -Eigen::Vector3d::UnitY();
      best.object = kSurfaceBackdrop;
      best.part = -1;
    }
  }
  if (best.object == kSurfaceNone) {
    best.t = 0;
    return best;
  }
  best.point = centre_ + best.t * dir;
  if (best.normal.dot(dir) > 0) best.normal = -best.normal;
  return best;
}

bool SceneTracer::occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& dir, double t_max) const {
  const Ray ray{from, dir};
  const double dir_norm2 = dir.squaredNorm();
  for (const auto& ref : parts_) {
    // Bounding-sphere rejection: closest approach of the ray to the sphere centre.
    const Eigen::Vector3d oc = ref.sphere_centre - from;
    const double t_closest = std::clamp(oc.dot(dir) / dir_norm2, 0.0, t_max);
    if ((from + t_closest * dir - ref.sphere_centre).squaredNorm() > ref.sphere_radius * ref.sphere_radius) continue;
    PartHit hit;
    if (intersect_part(*ref.part, ray, 1e-6, t_max, hit)) return true;
  }
  return false;
}

}  // namespace grconv::synth
