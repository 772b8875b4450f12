#include "model/tools/synth/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace grconv::synth {
namespace {

// World → part-local (yaw about z, then translation on the table).
Ray to_local(const Part& p, const Ray& r) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  const Eigen::Vector3d o = r.origin - Eigen::Vector3d(p.x, p.y, 0.0);
  return {{c * o.x() + s * o.y(), -s * o.x() + c * o.y(), o.z()},
          {c * r.dir.x() + s * r.dir.y(), -s * r.dir.x() + c * r.dir.y(), r.dir.z()}};
}

Eigen::Vector3d normal_to_world(const Part& p, const Eigen::Vector3d& n) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return Eigen::Vector3d(c * n.x() - s * n.y(), s * n.x() + c * n.y(), n.z()).normalized();
}

bool intersect_box(const Part& p, const Ray& r, double t_min, double t_max, double& t, Eigen::Vector3d& n) {
  const double lo[3] = {-p.a, -p.b, p.z0}, hi[3] = {p.a, p.b, p.z1};
  double t_near = -std::numeric_limits<double>::infinity(), t_far = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0;
  for (int i = 0; i < 3; ++i) {
    const double o = r.origin[i], d = r.dir[i];
    if (std::abs(d) < 1e-15) {
      if (o < lo[i] || o > hi[i]) return false;
      continue;
    }
    double t0 = (lo[i] - o) / d, t1 = (hi[i] - o) / d;
    double s = -1.0;
    if (t0 > t1) {
      std::swap(t0, t1);
      s = 1.0;
    }
    if (t0 > t_near) {
      t_near = t0;
      axis = i;
      sign = s;
    }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return false;
  }
  if (axis < 0 || t_near <= t_min || t_near >= t_max) return false;  // rays starting inside are ignored
  t = t_near;
  n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  return true;
}

bool intersect_upright(const Part& p, const Ray& r, double t_min, double t_max, double& t, Eigen::Vector3d& n) {
  bool found = false;
  t = t_max;
  const double ox = r.origin.x(), oy = r.origin.y(), dx = r.dir.x(), dy = r.dir.y();
  const double qa = dx * dx + dy * dy, qb = 2 * (ox * dx + oy * dy), qc = ox * ox + oy * oy - p.a * p.a;
  if (qa > 1e-15) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double ts = (-qb - std::sqrt(disc)) / (2 * qa);
      const double z = r.origin.z() + ts * r.dir.z();
      if (ts > t_min && ts < t && z >= p.z0 && z <= p.z1) {
        t = ts;
        n = {ox + ts * dx, oy + ts * dy, 0.0};
        found = true;
      }
    }
  }
  if (std::abs(r.dir.z()) > 1e-15) {
    for (double zc : {p.z1, p.z0}) {
      const double tc = (zc - r.origin.z()) / r.dir.z();
      const double x = ox + tc * dx, y = oy + tc * dy;
      if (tc > t_min && tc < t && x * x + y * y <= p.a * p.a) {
        t = tc;
        n = {0.0, 0.0, zc == p.z1 ? 1.0 : -1.0};
        found = true;
      }
    }
  }
  return found;
}

bool intersect_lying(const Part& p, const Ray& r, double t_min, double t_max, double& t, Eigen::Vector3d& n) {
  bool found = false;
  t = t_max;
  const double zc = p.z0 + p.b;
  const double oy = r.origin.y(), oz = r.origin.z() - zc, dy = r.dir.y(), dz = r.dir.z();
  const double qa = dy * dy + dz * dz, qb = 2 * (oy * dy + oz * dz), qc = oy * oy + oz * oz - p.b * p.b;
  if (qa > 1e-15) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double ts = (-qb - std::sqrt(disc)) / (2 * qa);
      const double x = r.origin.x() + ts * r.dir.x();
      if (ts > t_min && ts < t && std::abs(x) <= p.a) {
        t = ts;
        n = {0.0, oy + ts * dy, oz + ts * dz};
        found = true;
      }
    }
  }
  if (std::abs(r.dir.x()) > 1e-15) {
    for (double xc : {p.a, -p.a}) {
      const double tc = (xc - r.origin.x()) / r.dir.x();
      const double y = oy + tc * dy, z = oz + tc * dz;
      if (tc > t_min && tc < t && y * y + z * z <= p.b * p.b) {
        t = tc;
        n = {xc > 0 ? 1.0 : -1.0, 0.0, 0.0};
        found = true;
      }
    }
  }
  return found;
}

}  // namespace

bool intersect_part(const Part& part, const Ray& ray, double t_min, double t_max, PartHit& hit) {
  const Ray local = to_local(part, ray);
  double t = 0;
  Eigen::Vector3d n;
  bool found = false;
  switch (part.shape) {
    case PartShape::box: found = intersect_box(part, local, t_min, t_max, t, n); break;
    case PartShape::upright_cylinder: found = intersect_upright(part, local, t_min, t_max, t, n); break;
    case PartShape::lying_cylinder: found = intersect_lying(part, local, t_min, t_max, t, n); break;
  }
  if (!found) return false;
  hit.t = t;
  hit.normal = normal_to_world(part, n);
  return true;
}

std::vector<Eigen::Vector2d> oriented_rectangle(const Eigen::Vector2d& centre, double yaw, double hx, double hy) {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  return {centre - hx * ax - hy * ay, centre + hx * ax - hy * ay, centre + hx * ax + hy * ay,
          centre - hx * ax + hy * ay};
}

std::vector<Eigen::Vector2d> part_footprint(const Part& part) {
  const Eigen::Vector2d centre(part.x, part.y);
  if (part.shape == PartShape::box) return oriented_rectangle(centre, part.yaw, part.a, part.b);
  if (part.shape == PartShape::lying_cylinder) return oriented_rectangle(centre, part.yaw, part.a, part.b);
  constexpr int kSides = 16;
  const double r = part.a / std::cos(std::numbers::pi / kSides);  // circumscribed
  std::vector<Eigen::Vector2d> poly;
  for (int i = 0; i < kSides; ++i) {
    const double phi = 2 * std::numbers::pi * i / kSides;
    poly.push_back(centre + r * Eigen::Vector2d(std::cos(phi), std::sin(phi)));
  }
  return poly;
}

std::array<Eigen::Vector3d, 8> part_bounding_corners(const Part& part) {
  const double hx = part.a, hy = part.shape == PartShape::upright_cylinder ? part.a : part.b;
  const double c = std::cos(part.yaw), s = std::sin(part.yaw);
  std::array<Eigen::Vector3d, 8> corners;
  int k = 0;
  for (double z : {part.z0, part.z1})
    for (double sy : {-1.0, 1.0})
      for (double sx : {-1.0, 1.0}) {
        const double lx = sx * hx, ly = sy * hy;
        corners[size_t(k++)] = {part.x + c * lx - s * ly, part.y + s * lx + c * ly, z};
      }
  return corners;
}

bool convex_polygons_overlap(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& q) {
  for (const auto* poly : {&p, &q}) {
    const size_t n = poly->size();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % n] - (*poly)[i];
      const Eigen::Vector2d axis(-e.y(), e.x());
      double pmin = 1e300, pmax = -1e300, qmin = 1e300, qmax = -1e300;
      for (const auto& v : p) {
        pmin = std::min(pmin, axis.dot(v));
        pmax = std::max(pmax, axis.dot(v));
      }
      for (const auto& v : q) {
        qmin = std::min(qmin, axis.dot(v));
        qmax = std::max(qmax, axis.dot(v));
      }
      if (pmax < qmin || qmax < pmin) return false;
    }
  }
  return true;
}

}  // namespace grconv::synth
