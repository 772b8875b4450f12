#include "calib/kinematics/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "model/base/error.hpp"

namespace grconv::kin {

JointLimits limits_of(const ArmModel& arm, double speed_scale, double max_accel) {
  if (!(speed_scale > 0.0 && speed_scale <= 1.0)) throw Error("speed scale must be in (0, 1]");
  if (!(max_accel > 0.0)) throw Error("acceleration limit must be positive");
  JointLimits l;
  l.lower = arm.lower();
  l.upper = arm.upper();
  l.max_speed = arm.max_speed() * speed_scale;
  l.max_accel = JointVector::Constant(max_accel);
  return l;
}

JointTrajectory JointTrajectory::plan(const std::vector<JointVector>& waypoints, const JointLimits& limits) {
  if (waypoints.empty()) throw Error("trajectory: no waypoints");
  if (!(limits.max_speed.minCoeff() > 0.0) || !(limits.max_accel.minCoeff() > 0.0))
    throw Error("trajectory: speed and acceleration limits must be positive");
  for (size_t w = 0; w < waypoints.size(); ++w) {
    const JointVector& q = waypoints[w];
    if (!q.allFinite()) throw Error("trajectory: waypoint " + std::to_string(w) + " is not finite");
    for (int i = 0; i < kArmDof; ++i) {
      if (q[i] < limits.lower[i] || q[i] > limits.upper[i])
        throw Error("trajectory: waypoint " + std::to_string(w) + " joint " + std::to_string(i) + " = " +
                    std::to_string(q[i]) + " rad is outside [" + std::to_string(limits.lower[i]) + ", " +
                    std::to_string(limits.upper[i]) + "]");
    }
  }
  JointTrajectory traj;
  traj.waypoints_ = waypoints;
  traj.lower_ = limits.lower;
  traj.upper_ = limits.upper;
  double t = 0.0;
  traj.arrival_.push_back(0.0);
  // A hair under the limits so that rounding cannot push a sampled speed over them.
  constexpr double kMargin = 1.0 - 1e-9;
  for (size_t w = 1; w < waypoints.size(); ++w) {
    Segment g;
    g.from = waypoints[w - 1];
    g.delta = waypoints[w] - waypoints[w - 1];
    double rate = std::numeric_limits<double>::infinity(), accel = rate;
    for (int i = 0; i < kArmDof; ++i) {
      const double d = std::abs(g.delta[i]);
      if (d == 0.0) continue;
      rate = std::min(rate, limits.max_speed[i] / d);
      accel = std::min(accel, limits.max_accel[i] / d);
    }
    if (!std::isfinite(rate)) {  // zero-length segment: nothing to move
      traj.arrival_.push_back(t);
      continue;
    }
    rate *= kMargin;
    accel *= kMargin;
    if (rate * rate / accel <= 1.0) {  // trapezoid: reaches the peak rate
      g.ta = rate / accel;
      g.tc = (1.0 - rate * rate / accel) / rate;
    } else {  // triangle: accelerates to the midpoint, then brakes
      g.ta = std::sqrt(1.0 / accel);
      g.tc = 0.0;
      rate = accel * g.ta;
    }
    g.rate = rate;
    g.accel = accel;
    g.t0 = t;
    t += 2.0 * g.ta + g.tc;
    traj.segments_.push_back(g);
    traj.arrival_.push_back(t);
  }
  traj.duration_ = t;
  return traj;
}

void JointTrajectory::sample_segment(const Segment& g, double t, double& s, double& sd, double& sdd) const {
  const double tau = t - g.t0;
  const double total = 2.0 * g.ta + g.tc;
  if (tau <= 0.0) {
    s = sd = sdd = 0.0;
  } else if (tau < g.ta) {
    s = 0.5 * g.accel * tau * tau;
    sd = g.accel * tau;
    sdd = g.accel;
  } else if (tau < g.ta + g.tc) {
    s = 0.5 * g.accel * g.ta * g.ta + g.rate * (tau - g.ta);
    sd = g.rate;
    sdd = 0.0;
  } else if (tau < total) {
    const double r = total - tau;
    s = 1.0 - 0.5 * g.accel * r * r;
    sd = g.accel * r;
    sdd = -g.accel;
  } else {
    s = 1.0;
    sd = sdd = 0.0;
  }
}

void JointTrajectory::sample(double t, JointVector& q, JointVector& qd, JointVector& qdd) const {
  if (waypoints_.empty()) throw Error("trajectory: sampled before planning");
  if (segments_.empty() || t >= duration_) {
    q = waypoints_.back();
    qd.setZero();
    qdd.setZero();
    return;
  }
  // Segments are few (a handful of waypoints): a linear scan beats a search here.
  size_t k = 0;
  while (k + 1 < segments_.size() && t >= segments_[k + 1].t0) ++k;
  const Segment& g = segments_[k];
  double s, sd, sdd;
  sample_segment(g, t, s, sd, sdd);
  // Rounding in from + s·delta may step an ulp past a limit at the ends: clamp into the box.
  q = (g.from + s * g.delta).cwiseMax(lower_).cwiseMin(upper_);
  qd = sd * g.delta;
  qdd = sdd * g.delta;
}

size_t JointTrajectory::next_waypoint(double t) const {
  size_t i = 0;
  while (i < arrival_.size() && arrival_[i] <= t) ++i;
  return i;
}

void JointTrajectory::sample(double t, JointVector& q) const {
  JointVector qd, qdd;
  sample(t, q, qd, qdd);
}

}  // namespace grconv::kin
