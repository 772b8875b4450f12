#pragma once
// The solid parts synthetic objects are built from, resting on the table (world z = 0 is the table
// surface): boxes, upright cylinders and cylinders lying on their side. Each part has a yaw about
// the table normal and a position on the table; rays are intersected analytically in its local frame.
#include <array>
#include <vector>

#include <Eigen/Core>

namespace grconv::synth {

enum class PartShape { box, upright_cylinder, lying_cylinder };

struct Part {
  PartShape shape = PartShape::box;
  double x = 0, y = 0, yaw = 0;  // placement on the table (world metres / radians)
  // box: half extents along local x / y; upright cylinder: radius = a; lying cylinder: half length
  // along local x = a, radius = b.
  double a = 0, b = 0;
  double z0 = 0, z1 = 0;  // bottom and top heights above the table (lying cylinder: z1 = z0 + 2b)
};

struct Ray {
  Eigen::Vector3d origin, dir;  // dir need not be unit length: hits are reported as origin + t·dir
};

struct PartHit {
  double t;
  Eigen::Vector3d normal;  // unit, world frame, facing outwards
};

// Nearest hit with t in (t_min, t_max); false when the ray misses.
bool intersect_part(const Part& part, const Ray& ray, double t_min, double t_max, PartHit& hit);

// Convex outline of the part on the table (world xy, counter-clockwise); cylinders as a
// circumscribed 16-gon, so a footprint test never misses a contact.
std::vector<Eigen::Vector2d> part_footprint(const Part& part);

// The 8 corners of the part's local bounding box, in world coordinates.
std::array<Eigen::Vector3d, 8> part_bounding_corners(const Part& part);

// Separating-axis overlap test of two convex polygons (counter-clockwise).
bool convex_polygons_overlap(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& q);

// Convenience: a yawed rectangle (centre, half extents along its own axes) as a CCW polygon.
std::vector<Eigen::Vector2d> oriented_rectangle(const Eigen::Vector2d& centre, double yaw, double half_x,
                                                double half_y);

}  // namespace grconv::synth
