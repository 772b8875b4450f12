#pragma once
// Inverse kinematics: damped least squares (Levenberg–Marquardt damping) on position and orientation, joint
// limits as an active set (a joint at its limit that the step would push further out is frozen), a pull
// towards the seed in the null space, and several seeds (the caller's, the neutral pose, random ones).
#include <cstdint>
#include <string>

#include "calib/kinematics/arm_model.hpp"

namespace grconv::kin {

struct IkOptions {
  double position_tolerance = 1e-4;     // m: converged when both errors are below these
  double orientation_tolerance = 1e-3;  // rad
  int max_iterations = 200;             // per seed
  int random_seeds = 12;                // after the caller's seed and the neutral pose
  std::uint64_t rng_seed = 0x9e3779b97f4a7c15ull;
  double rotation_weight = 0.3;  // m per rad: how orientation error trades against position error
  double nullspace_gain = 0.05;  // pull towards the seed in the null space (keeps solutions close)
  int solutions_to_compare = 3;  // converged solutions gathered before picking the one nearest the seed
};

struct IkResult {
  bool ok = false;
  JointVector q = JointVector::Zero();  // the best configuration found (within limits)
  double position_error = 0;            // m, at q
  double orientation_error = 0;         // rad, at q
  int iterations = 0;                   // summed over all seeds tried
  int seeds_tried = 0;
  std::string reason;  // why it failed (empty when ok)
};

// Maximum distance from the shoulder (s0 joint origin) to the tool point: no pose farther away is reachable.
double max_reach(const ArmModel& arm);

IkResult solve_ik(const ArmModel& arm, const Eigen::Isometry3d& target, const JointVector& seed,
                  const IkOptions& options = {});

}  // namespace grconv::kin
