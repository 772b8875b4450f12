#pragma once
// Time-parameterised joint trajectories through waypoints. Each segment is a straight line in joint space
// with one synchronised trapezoidal speed profile s(t) ∈ [0, 1]: every joint starts and stops together, and
// the profile's peak rate and acceleration are chosen so that no joint exceeds its speed or acceleration
// limit. Joint-space boxes are convex, so a segment between two in-limit waypoints stays in limits.
#include <vector>

#include "calib/kinematics/arm_model.hpp"

namespace grconv::kin {

struct JointLimits {
  JointVector lower, upper;  // rad
  JointVector max_speed;     // rad/s
  JointVector max_accel;     // rad/s²
};
// The arm's limits with the speeds scaled by `speed_scale` (0, 1] and a uniform acceleration limit.
JointLimits limits_of(const ArmModel& arm, double speed_scale = 1.0, double max_accel = 4.0);

class JointTrajectory {
 public:
  JointTrajectory() = default;
  // Throws grconv::Error when there is no waypoint, one is outside the limits or not finite, or a limit is
  // not positive.
  static JointTrajectory plan(const std::vector<JointVector>& waypoints, const JointLimits& limits);

  double duration() const { return duration_; }
  bool empty() const { return waypoints_.empty(); }
  const JointVector& start() const { return waypoints_.front(); }
  const JointVector& goal() const { return waypoints_.back(); }
  const std::vector<JointVector>& waypoints() const { return waypoints_; }
  // Index of the first waypoint reached after time t (waypoints().size() when t is past the end).
  size_t next_waypoint(double t) const;
  // Position, velocity and acceleration at time t (clamped to [0, duration]); allocates nothing.
  void sample(double t, JointVector& q, JointVector& qd, JointVector& qdd) const;
  void sample(double t, JointVector& q) const;

 private:
  struct Segment {
    JointVector from, delta;  // q(s) = from + s·delta
    double t0;                // start time
    double ta, tc;            // acceleration (= deceleration) time, cruise time
    double rate, accel;       // peak ds/dt and d²s/dt²
  };
  void sample_segment(const Segment& g, double t, double& s, double& sd, double& sdd) const;

  std::vector<JointVector> waypoints_;
  std::vector<double> arrival_;  // time each waypoint is reached
  std::vector<Segment> segments_;
  JointVector lower_, upper_;
  double duration_ = 0;
};

}  // namespace grconv::kin
