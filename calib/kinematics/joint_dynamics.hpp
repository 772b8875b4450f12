#pragma once
// The simulated arm's physics: each joint follows its position command as a first-order lag with time
// constant τ, its speed saturated at the joint's limit, its position kept within the limits. Integrated
// exactly (the saturated stretch linearly, the rest exponentially), so the step size does not matter.
#include "calib/kinematics/arm_model.hpp"

namespace grconv::kin {

class FirstOrderJoints {
 public:
  FirstOrderJoints(const ArmModel& arm, double time_constant, const JointVector& initial);

  // Commands outside the limits are clamped to them; a non-finite command throws grconv::Error.
  void set_target(const JointVector& target);
  void step(double dt);

  const JointVector& position() const { return q_; }
  const JointVector& velocity() const { return qd_; }
  const JointVector& target() const { return target_; }

 private:
  JointVector lower_, upper_, max_speed_;
  double tau_;
  JointVector q_, qd_, target_;
};

// A parallel gripper on Baxter's command scale: 0 = closed … 100 = open, moving at a fixed rate.
class SimulatedGripper {
 public:
  explicit SimulatedGripper(double rate_per_s = 200.0, double initial = 100.0);
  void command(double position);  // clamped to [0, 100]; a non-finite command throws grconv::Error
  void step(double dt);
  double position() const { return position_; }
  double target() const { return target_; }
  bool moving() const { return position_ != target_; }

 private:
  double rate_, position_, target_;
};

}  // namespace grconv::kin
