#include "calib/kinematics/inverse.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"

namespace grconv::kin {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct TaskError {
  Vector6 weighted = Vector6::Zero();  // [position (m); rotation vector × rotation_weight]
  double position = 0;                 // m
  double rotation = 0;                 // rad
  double cost = 0;                     // squared norm of `weighted`
};

TaskError task_error(const ArmModel& arm, const Eigen::Isometry3d& target, const JointVector& q, double w) {
  const Eigen::Isometry3d tool = forward_kinematics(arm, q);
  TaskError e;
  const Eigen::Vector3d dp = target.translation() - tool.translation();
  const Eigen::Vector3d dr = rotation_error(tool.linear(), target.linear());
  e.weighted << dp, w * dr;
  e.position = dp.norm();
  e.rotation = dr.norm();
  e.cost = e.weighted.squaredNorm();
  return e;
}

struct Run {
  JointVector q = JointVector::Zero();
  TaskError error;
  int iterations = 0;
  bool converged = false;
};

bool converged(const TaskError& e, const IkOptions& o) {
  return e.position <= o.position_tolerance && e.rotation <= o.orientation_tolerance;
}

// Damped least-squares step with the joints in `frozen` held; adds the null-space pull when `pull` is set.
JointVector dls_step(const Jacobian& jw, const Vector6& e, const std::array<bool, kArmDof>& frozen, double lambda,
                     const JointVector* pull) {
  Jacobian jf = jw;
  for (int i = 0; i < kArmDof; ++i)
    if (frozen[i]) jf.col(i).setZero();
  const Matrix6 a = jf * jf.transpose() + lambda * lambda * Matrix6::Identity();
  const Eigen::LDLT<Matrix6> ldlt(a);
  JointVector dq = jf.transpose() * ldlt.solve(e);
  if (pull) {
    JointVector ns = *pull;
    for (int i = 0; i < kArmDof; ++i)
      if (frozen[i]) ns[i] = 0.0;
    dq += ns - jf.transpose() * ldlt.solve(jf * ns);  // (I − J⁺J)·pull with the damped pseudo-inverse
  }
  return dq;
}

Run solve_from(const ArmModel& arm, const Eigen::Isometry3d& target, const JointVector& start,
               const JointVector& preferred, const IkOptions& o) {
  const JointVector lo = arm.lower(), hi = arm.upper();
  Run run;
  run.q = arm.clamp(start);
  run.error = task_error(arm, target, run.q, o.rotation_weight);
  double lambda = 0.05;
  constexpr double kMinLambda = 1e-5, kMaxLambda = 5.0, kMaxJointStep = 0.4;  // rad per iteration
  Eigen::Matrix<double, 6, 6> w = Eigen::Matrix<double, 6, 6>::Identity();
  w.diagonal().tail<3>().setConstant(o.rotation_weight);
  while (run.iterations < o.max_iterations && !(run.converged = converged(run.error, o))) {
    ++run.iterations;
    const Jacobian jw = w * jacobian(arm, run.q);
    const JointVector pull = o.nullspace_gain * (preferred - run.q);
    bool accepted = false;
    for (int attempt = 0; attempt < 2 && !accepted; ++attempt) {
      const JointVector* use_pull = (attempt == 0 && o.nullspace_gain > 0) ? &pull : nullptr;
      // Active set: freeze a joint sitting at a limit when the step would push it further out.
      std::array<bool, kArmDof> frozen{};
      JointVector dq;
      for (int pass = 0; pass <= kArmDof; ++pass) {
        dq = dls_step(jw, run.error.weighted, frozen, lambda, use_pull);
        bool changed = false;
        for (int i = 0; i < kArmDof; ++i) {
          const bool at_lo = run.q[i] <= lo[i] + 1e-12 && dq[i] < 0;
          const bool at_hi = run.q[i] >= hi[i] - 1e-12 && dq[i] > 0;
          if (!frozen[i] && (at_lo || at_hi)) frozen[i] = changed = true;
        }
        if (!changed) break;
      }
      const double biggest = dq.cwiseAbs().maxCoeff();
      if (biggest > kMaxJointStep) dq *= kMaxJointStep / biggest;
      const JointVector candidate = arm.clamp(run.q + dq);
      const TaskError e = task_error(arm, target, candidate, o.rotation_weight);
      if (e.cost < run.error.cost) {
        run.q = candidate;
        run.error = e;
        accepted = true;
      }
    }
    if (accepted) {
      lambda = std::max(lambda * 0.5, kMinLambda);
    } else {
      lambda *= 4.0;
      if (lambda > kMaxLambda) break;  // no descent direction left from here: a local minimum
    }
  }
  return run;
}

}  // namespace

double max_reach(const ArmModel& arm) {
  double reach = arm.flange_to_tool.translation().norm();
  for (int i = 1; i < kArmDof; ++i) reach += arm.origins[i].translation().norm();
  return reach;
}

IkResult solve_ik(const ArmModel& arm, const Eigen::Isometry3d& target, const JointVector& seed,
                  const IkOptions& options) {
  IkResult result;
  char buf[256];
  const Eigen::Vector3d shoulder = (arm.base_to_mount * arm.origins[0]).translation();
  const double distance = (target.translation() - shoulder).norm();
  const double reach = max_reach(arm);
  if (!target.matrix().allFinite()) {
    result.reason = "target pose is not finite";
    return result;
  }
  if (distance > reach) {
    std::snprintf(buf, sizeof buf, "outside the workspace: %.3f m from the shoulder, reach %.3f m", distance, reach);
    result.reason = buf;
    return result;
  }
  if (!seed.allFinite()) {
    result.reason = "seed is not finite";
    return result;
  }

  const JointVector preferred = arm.clamp(seed);
  std::vector<JointVector> starts{preferred, baxter_neutral()};
  std::mt19937_64 rng(options.rng_seed);
  for (int k = 0; k < options.random_seeds; ++k) {
    JointVector q;
    for (int i = 0; i < kArmDof; ++i) {
      const double span = arm.joints[i].upper - arm.joints[i].lower;
      std::uniform_real_distribution<double> u(arm.joints[i].lower + 0.1 * span, arm.joints[i].upper - 0.1 * span);
      q[i] = u(rng);
    }
    starts.push_back(q);
  }

  Run best;
  best.error.cost = std::numeric_limits<double>::infinity();
  bool have_solution = false;
  double best_distance = std::numeric_limits<double>::infinity();
  int found = 0;
  for (size_t s = 0; s < starts.size(); ++s) {
    const Run run = solve_from(arm, target, starts[s], preferred, options);
    result.iterations += run.iterations;
    ++result.seeds_tried;
    if (run.converged) {
      const double d = (run.q - preferred).cwiseAbs().maxCoeff();
      if (!have_solution || d < best_distance) {
        best = run;
        best_distance = d;
      }
      have_solution = true;
      ++found;
      if (s == 0 || found >= options.solutions_to_compare) break;  // the caller's own seed: the continuation
    } else if (!have_solution && run.error.cost < best.error.cost) {
      best = run;
    }
  }
  result.q = best.q;
  result.position_error = best.error.position;
  result.orientation_error = best.error.rotation;
  result.ok = have_solution;
  if (!result.ok) {
    std::snprintf(buf, sizeof buf,
                  "no joint solution within %.2f mm / %.3f deg: best %.1f mm / %.2f deg after %d seeds",
                  options.position_tolerance * 1e3, options.orientation_tolerance * 180.0 / std::numbers::pi,
                  best.error.position * 1e3, best.error.rotation * 180.0 / std::numbers::pi, result.seeds_tried);
    result.reason = buf;
  }
  return result;
}

}  // namespace grconv::kin
