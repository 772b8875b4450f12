#include "model/tools/synth/objects.hpp"

#include <algorithm>
#include <cmath>

namespace grconv::synth {
namespace {

Part box(double x, double y, double yaw, double half_x, double half_y, double z0, double z1) {
  return {PartShape::box, x, y, yaw, half_x, half_y, z0, z1};
}

// HSV → linear RGB; saturated and muted colours alike, never as bright as the table.
Eigen::Vector3d random_albedo(SceneRandom& rng) {
  const double h = rng.uniform(0.0, 6.0), s = rng.uniform(0.35, 1.0), v = rng.uniform(0.15, 0.85);
  const double c = v * s, xm = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  Eigen::Vector3d rgb;
  switch (int(h)) {
    case 0: rgb = {c, xm, 0}; break;
    case 1: rgb = {xm, c, 0}; break;
    case 2: rgb = {0, c, xm}; break;
    case 3: rgb = {0, xm, c}; break;
    case 4: rgb = {xm, 0, c}; break;
    default: rgb = {c, 0, xm}; break;
  }
  return rgb + Eigen::Vector3d::Constant(m);
}

// Re-centres the parts on their footprint's bounding box and records the footprint radius.
void centre_parts(SynthObject& o) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : o.parts)
    for (const auto& v : part_footprint(p)) {
      x0 = std::min(x0, v.x());
      x1 = std::max(x1, v.x());
      y0 = std::min(y0, v.y());
      y1 = std::max(y1, v.y());
    }
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  o.radius = 0;
  for (auto& p : o.parts) {
    p.x -= cx;
    p.y -= cy;
    for (const auto& v : part_footprint(p)) o.radius = std::max(o.radius, v.norm());
  }
}

}  // namespace

const char* object_kind_name(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::box: return "box";
    case ObjectKind::cylinder: return "cylinder";
    case ObjectKind::lying_cylinder: return "lying_cylinder";
    case ObjectKind::l_shape: return "l_shape";
    case ObjectKind::t_shape: return "t_shape";
    case ObjectKind::mug: return "mug";
    case ObjectKind::tool: return "tool";
  }
  return "?";
}

SynthObject make_object(ObjectKind kind, SceneRandom& rng) {
  SynthObject o;
  o.kind = kind;
  switch (kind) {
    case ObjectKind::box: {
      const double lx = rng.uniform(0.03, 0.14), ly = rng.uniform(0.02, 0.07), h = rng.uniform(0.015, 0.08);
      o.parts.push_back(box(0, 0, 0, lx / 2, ly / 2, 0, h));
      break;
    }
    case ObjectKind::cylinder: {
      const double r = rng.uniform(0.015, 0.04), h = rng.uniform(0.03, 0.12);
      o.parts.push_back({PartShape::upright_cylinder, 0, 0, 0, r, 0, 0, h});
      break;
    }
    case ObjectKind::lying_cylinder: {
      const double r = rng.uniform(0.01, 0.03), len = rng.uniform(0.06, 0.16);
      o.parts.push_back({PartShape::lying_cylinder, 0, 0, 0, len / 2, r, 0, 2 * r});
      break;
    }
    case ObjectKind::l_shape: {
      const double la = rng.uniform(0.06, 0.12), lb = rng.uniform(0.06, 0.12);
      const double t1 = rng.uniform(0.018, 0.035), t2 = rng.uniform(0.018, 0.035), h = rng.uniform(0.015, 0.045);
      o.parts.push_back(box(la / 2, t1 / 2, 0, la / 2, t1 / 2, 0, h));  // arm along x
      o.parts.push_back(box(t2 / 2, lb / 2, 0, t2 / 2, lb / 2, 0, h));  // arm along y
      break;
    }
    case ObjectKind::t_shape: {
      const double bar = rng.uniform(0.08, 0.14), stem = rng.uniform(0.05, 0.10);
      const double t1 = rng.uniform(0.018, 0.035), t2 = rng.uniform(0.018, 0.035), h = rng.uniform(0.015, 0.04);
      o.parts.push_back(box(0, t1 / 2, 0, bar / 2, t1 / 2, 0, h));      // the bar
      o.parts.push_back(box(0, -stem / 2, 0, t2 / 2, stem / 2, 0, h));  // the stem below it
      break;
    }
    case ObjectKind::mug: {
      const double r = rng.uniform(0.03, 0.042), h = rng.uniform(0.07, 0.11);
      const double reach = rng.uniform(0.025, 0.035), thick = rng.uniform(0.008, 0.012);
      o.parts.push_back({PartShape::upright_cylinder, 0, 0, 0, r, 0, 0, h});
      // The handle: a plate standing out from the wall (overlapping it slightly so it is attached).
      o.parts.push_back(box(r + reach / 2 - 0.003, 0, 0, reach / 2 + 0.003, thick / 2, 0.2 * h, 0.85 * h));
      break;
    }
    case ObjectKind::tool: {
      const double handle = rng.uniform(0.10, 0.16);
      const double head_along = rng.uniform(0.025, 0.04), head_across = rng.uniform(0.06, 0.09);
      const double head_h = rng.uniform(0.02, 0.04);
      if (rng.chance(0.5)) {
        const double r = rng.uniform(0.008, 0.014);
        o.parts.push_back({PartShape::lying_cylinder, handle / 2, 0, 0, handle / 2, r, 0, 2 * r});
      } else {
        const double t = rng.uniform(0.015, 0.025);
        o.parts.push_back(box(handle / 2, 0, 0, handle / 2, t / 2, 0, rng.uniform(0.012, 0.025)));
      }
      o.parts.push_back(box(handle + head_along / 2 - 0.002, 0, 0, head_along / 2, head_across / 2, 0, head_h));
      break;
    }
  }
  o.albedo = random_albedo(rng);
  o.dark_to_ir = o.albedo.maxCoeff() < 0.25 && rng.chance(0.5);
  centre_parts(o);
  return o;
}

void place_object(SynthObject& object, double x, double y, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (auto& p : object.parts) {
    const double px = p.x, py = p.y;
    p.x = x + c * px - s * py;
    p.y = y + s * px + c * py;
    p.yaw += yaw;
  }
  object.x = x;
  object.y = y;
  object.yaw = yaw;
}

}  // namespace grconv::synth
