#include "calib/kinematics/joint_dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "model/base/error.hpp"

namespace grconv::kin {

FirstOrderJoints::FirstOrderJoints(const ArmModel& arm, double time_constant, const JointVector& initial)
    : lower_(arm.lower()), upper_(arm.upper()), max_speed_(arm.max_speed()), tau_(time_constant) {
  if (!(time_constant > 0.0)) throw Error("joint time constant must be positive");
  if (!initial.allFinite()) throw Error("initial joint positions are not finite");
  q_ = initial.cwiseMax(lower_).cwiseMin(upper_);
  qd_.setZero();
  target_ = q_;
}

void FirstOrderJoints::set_target(const JointVector& target) {
  if (!target.allFinite()) throw Error("joint command is not finite");
  target_ = target.cwiseMax(lower_).cwiseMin(upper_);
}

void FirstOrderJoints::step(double dt) {
  if (!(dt > 0.0)) return;
  for (int i = 0; i < kArmDof; ++i) {
    const double q0 = q_[i];
    double err = target_[i] - q0;
    double q = q0;
    double left = dt;
    // Saturated: move at the speed limit until the lag's own speed |err|/τ drops to it.
    const double sat_err = max_speed_[i] * tau_;
    if (std::abs(err) > sat_err) {
      const double t_sat = std::min(left, (std::abs(err) - sat_err) / max_speed_[i]);
      q += std::copysign(max_speed_[i] * t_sat, err);
      left -= t_sat;
      err = target_[i] - q;
    }
    if (left > 0.0) q = target_[i] - err * std::exp(-left / tau_);
    q_[i] = std::clamp(q, lower_[i], upper_[i]);
    qd_[i] = (q_[i] - q0) / dt;
  }
}

SimulatedGripper::SimulatedGripper(double rate_per_s, double initial)
    : rate_(rate_per_s), position_(std::clamp(initial, 0.0, 100.0)), target_(position_) {
  if (!(rate_per_s > 0.0)) throw Error("gripper rate must be positive");
}

void SimulatedGripper::command(double position) {
  if (!std::isfinite(position)) throw Error("gripper command is not finite");
  target_ = std::clamp(position, 0.0, 100.0);
}

void SimulatedGripper::step(double dt) {
  if (!(dt > 0.0)) return;
  const double max_move = rate_ * dt;
  const double err = target_ - position_;
  position_ = std::abs(err) <= max_move ? target_ : position_ + std::copysign(max_move, err);
}

}  // namespace grconv::kin
