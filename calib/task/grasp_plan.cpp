#include "calib/task/grasp_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "calib/frames.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/inverse.hpp"
#include "model/base/error.hpp"

namespace grconv::task {
namespace {

constexpr int kMaxBisections = 6;
constexpr double kLineOrientationTolerance = 2.0 * std::numbers::pi / 180.0;
constexpr double kMaxLineJointMotion = 1.5;  // rad for one straight line: more means a configuration flip

std::string vec3(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
  return buf;
}

double travel(const kin::JointVector& a, const kin::JointVector& b) { return (a - b).cwiseAbs().sum(); }

Eigen::Isometry3d raised(const Eigen::Isometry3d& pose, double dz) {
  Eigen::Isometry3d p = pose;
  p.translation().z() += dz;
  return p;
}

}  // namespace

GraspPlanner::GraspPlanner(const PickPlaceConfig& config)
    : config_(config), arm_(kin::baxter_arm(config.limb, config.hand_to_tip_m)) {
  config_.validate();
}

Eigen::Isometry3d GraspPlanner::grasp_pose(const CameraGrasp& g, double* yaw_out, Eigen::Vector3d* surface_out) const {
  if (!g.depth_valid) throw Error("no valid depth at the grasp centre");
  if (!g.p_camera.allFinite() || !(g.p_camera.z() > 0.0) || !std::isfinite(g.angle))
    throw Error("camera-frame point " + vec3(g.p_camera) + " is not a valid point in front of the camera");
  const Eigen::Vector3d surface = config_.base_T_camera * g.p_camera;
  Eigen::Vector3d target = surface - Eigen::Vector3d(0.0, 0.0, config_.grasp_depth_m);
  target.z() = std::max(target.z(), config_.table_z_m + config_.table_clearance_m);  // never into the table
  if (!config_.workspace.contains(target))
    throw Error("target " + vec3(target) + " m is outside the workspace " + vec3(config_.workspace.min) + "–" +
                vec3(config_.workspace.max));
  const double yaw = calib::closing_axis_yaw(config_.base_T_camera, g.p_camera, g.angle);
  if (yaw_out) *yaw_out = yaw;
  if (surface_out) *surface_out = surface;
  return calib::top_down_pose(target, yaw);
}

bool GraspPlanner::bisect(const Eigen::Isometry3d& a, const kin::JointVector& qa, const Eigen::Isometry3d& b,
                          const kin::JointVector& qb, int depth, std::vector<kin::JointVector>& out, std::string& why,
                          int* iterations) const {
  const Eigen::Vector3d pa = a.translation(), pb = b.translation();
  const Eigen::Vector3d dir = pb - pa;
  const double len2 = dir.squaredNorm();
  bool straight = true;
  for (double s : {0.25, 0.5, 0.75}) {
    const Eigen::Isometry3d t = kin::forward_kinematics(arm_, qa + s * (qb - qa));
    const Eigen::Vector3d p = t.translation();
    const double along = len2 > 0 ? std::clamp((p - pa).dot(dir) / len2, 0.0, 1.0) : 0.0;
    const double off_line = (p - (pa + along * dir)).norm();
    const double turn = kin::rotation_angle(t.linear(), a.linear());
    if (off_line > config_.straightness_m || turn > kLineOrientationTolerance) straight = false;
  }
  if (straight) {
    out.push_back(qb);
    return true;
  }
  if (depth >= kMaxBisections) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "cannot keep the tool within %.1f mm of a straight line",
                  config_.straightness_m * 1e3);
    why = buf;
    return false;
  }
  Eigen::Isometry3d mid = a;
  mid.translation() = 0.5 * (pa + pb);
  const kin::IkResult r = kin::solve_ik(arm_, mid, 0.5 * (qa + qb), config_.ik);
  if (iterations) *iterations += r.iterations;
  if (!r.ok) {
    why = "midpoint " + vec3(mid.translation()) + ": " + r.reason;
    return false;
  }
  return bisect(a, qa, mid, r.q, depth + 1, out, why, iterations) &&
         bisect(mid, r.q, b, qb, depth + 1, out, why, iterations);
}

std::optional<std::vector<kin::JointVector>> GraspPlanner::straight_line(const Eigen::Isometry3d& from,
                                                                         const kin::JointVector& q_from,
                                                                         const Eigen::Isometry3d& to, std::string& why,
                                                                         int* iterations) const {
  const kin::IkResult end = kin::solve_ik(arm_, to, q_from, config_.ik);
  if (iterations) *iterations += end.iterations;
  if (!end.ok) {
    why = "end " + vec3(to.translation()) + ": " + end.reason;
    return std::nullopt;
  }
  const double jump = (end.q - q_from).cwiseAbs().maxCoeff();
  if (jump > kMaxLineJointMotion) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "the line needs a %.2f rad joint motion (a configuration change)", jump);
    why = buf;
    return std::nullopt;
  }
  std::vector<kin::JointVector> path{q_from};
  if (!bisect(from, q_from, to, end.q, 0, path, why, iterations)) return std::nullopt;
  return path;
}

std::optional<GraspPlan> GraspPlanner::plan_one(const CameraGrasp& g, int index, const kin::JointVector& current,
                                                std::string& why) const {
  if (!(g.quality >= config_.min_quality)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "quality %.3f below %.3f", g.quality, config_.min_quality);
    why = buf;
    return std::nullopt;
  }
  double yaw = 0;
  Eigen::Vector3d surface;
  Eigen::Isometry3d pose;
  try {
    pose = grasp_pose(g, &yaw, &surface);
  } catch (const Error& e) {
    why = e.what();
    return std::nullopt;
  }
  std::optional<GraspPlan> best;
  double best_cost = 0;
  std::string reasons;
  // A parallel gripper grasps the same way turned by π: plan both and keep the one that moves less.
  for (double y : {yaw, calib::wrap_angle(yaw + std::numbers::pi)}) {
    GraspPlan p;
    p.index = index;
    p.surface_base = surface;
    p.yaw = y;
    p.grasp = calib::top_down_pose(pose.translation(), y);
    p.pregrasp = raised(p.grasp, config_.hover_m);
    p.place = calib::top_down_pose(config_.place_position_m, y);
    p.place_hover = raised(p.place, config_.hover_m);
    std::string step_why;
    char label[48];
    std::snprintf(label, sizeof label, "yaw %.0f deg: ", y * 180.0 / std::numbers::pi);
    const kin::IkResult pre = kin::solve_ik(arm_, p.pregrasp, current, config_.ik);
    p.ik_iterations += pre.iterations;
    if (!pre.ok) {
      reasons += std::string(reasons.empty() ? "" : "; ") + label + "pre-grasp " + vec3(p.pregrasp.translation()) +
                 ": " + pre.reason;
      continue;
    }
    auto approach = straight_line(p.pregrasp, pre.q, p.grasp, step_why, &p.ik_iterations);
    if (!approach) {
      reasons += std::string(reasons.empty() ? "" : "; ") + label + "descent " + step_why;
      continue;
    }
    const kin::IkResult hover = kin::solve_ik(arm_, p.place_hover, pre.q, config_.ik);
    p.ik_iterations += hover.iterations;
    if (!hover.ok) {
      reasons += std::string(reasons.empty() ? "" : "; ") + label + "place approach " +
                 vec3(p.place_hover.translation()) + ": " + hover.reason;
      continue;
    }
    auto place = straight_line(p.place_hover, hover.q, p.place, step_why, &p.ik_iterations);
    if (!place) {
      reasons += std::string(reasons.empty() ? "" : "; ") + label + "place descent " + step_why;
      continue;
    }
    p.approach = std::move(*approach);
    p.place_path = std::move(*place);
    const double cost = travel(pre.q, current) + travel(hover.q, pre.q);
    if (!best || cost < best_cost) {
      best_cost = cost;
      best = std::move(p);
    }
  }
  if (!best) why = reasons;
  return best;
}

PlanResult GraspPlanner::plan(const std::vector<CameraGrasp>& grasps, const kin::JointVector& current) const {
  PlanResult result;
  const int n = std::min<int>(static_cast<int>(grasps.size()), config_.max_candidates);
  for (int i = 0; i < n; ++i) {
    std::string why;
    auto p = plan_one(grasps[static_cast<size_t>(i)], i, current, why);
    if (p) {
      result.plan = std::move(p);
      return result;
    }
    result.refused.push_back({i, why});
  }
  return result;
}

}  // namespace grconv::task
