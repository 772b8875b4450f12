#include "model/tools/synth/grasp_planner.hpp"

#include <cmath>
#include <numbers>

namespace grconv::synth {
namespace {

// Positions along [-half, half] spaced at most `spacing` apart, keeping a finger's half width inside.
std::vector<double> positions_along(double half, double finger_half, double spacing) {
  const double usable = half - finger_half;
  if (usable <= 0) return {0.0};
  const int n = int(std::ceil(2 * usable / spacing)) + 1;
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(-usable + 2 * usable * i / (n - 1));
  return out;
}

GraspCandidate at_local(const Part& p, double lx, double ly, double z, double local_yaw, double contact) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  GraspCandidate g;
  g.centre = {p.x + c * lx - s * ly, p.y + s * lx + c * ly, z};
  g.closing_yaw = p.yaw + local_yaw;
  g.contact = contact;
  return g;
}

}  // namespace

std::vector<GraspCandidate> part_grasp_candidates(const Part& p, const GripperModel& g) {
  std::vector<GraspCandidate> out;
  if (p.z1 < g.min_height) return out;
  const double fh = 0.5 * g.finger_width;
  switch (p.shape) {
    case PartShape::box:
      // Closing along local y (between the ±y faces) at positions along x, and the other way round.
      if (2 * p.b <= g.max_contact)
        for (double x : positions_along(p.a, fh, g.spacing))
          out.push_back(at_local(p, x, 0, p.z1, std::numbers::pi / 2, 2 * p.b));
      if (2 * p.a <= g.max_contact)
        for (double y : positions_along(p.b, fh, g.spacing)) out.push_back(at_local(p, 0, y, p.z1, 0.0, 2 * p.a));
      break;
    case PartShape::upright_cylinder:
      if (2 * p.a <= g.max_contact)
        for (int k = 0; k < g.angle_steps; ++k)
          out.push_back(at_local(p, 0, 0, p.z1, std::numbers::pi * k / g.angle_steps, 2 * p.a));
      break;
    case PartShape::lying_cylinder:
      if (2 * p.b <= g.max_contact)
        for (double x : positions_along(p.a, fh, g.spacing))
          out.push_back(at_local(p, x, 0, p.z1, std::numbers::pi / 2, 2 * p.b));
      break;
  }
  return out;
}

bool fingers_collide(const GraspCandidate& grasp, const std::vector<SynthObject>& objects, const GripperModel& g) {
  const Eigen::Vector2d centre = grasp.centre.head<2>();
  const Eigen::Vector2d axis(std::cos(grasp.closing_yaw), std::sin(grasp.closing_yaw));
  const double offset = 0.5 * grasp.contact + g.finger_gap + 0.5 * g.finger_thickness;
  for (double side : {-1.0, 1.0}) {
    const auto finger = oriented_rectangle(centre + side * offset * axis, grasp.closing_yaw, 0.5 * g.finger_thickness,
                                           0.5 * g.finger_width);
    for (const auto& object : objects)
      for (const auto& part : object.parts)
        if (convex_polygons_overlap(finger, part_footprint(part))) return true;
  }
  return false;
}

std::vector<GraspCandidate> plan_grasps(const std::vector<SynthObject>& objects, const GripperModel& gripper) {
  std::vector<GraspCandidate> out;
  for (size_t o = 0; o < objects.size(); ++o)
    for (size_t p = 0; p < objects[o].parts.size(); ++p)
      for (auto candidate : part_grasp_candidates(objects[o].parts[p], gripper)) {
        if (fingers_collide(candidate, objects, gripper)) continue;
        candidate.object = int(o);
        candidate.part = int(p);
        out.push_back(candidate);
      }
  return out;
}

}  // namespace grconv::synth
