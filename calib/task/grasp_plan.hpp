#pragma once
// From camera-frame grasps to a checked joint-space plan: each candidate (best first) is validated,
// moved into the base frame with the hand-eye transform, given a top-down gripper pose whose closing axis
// follows the image angle, and solved for pre-grasp, the vertical descent, and the place approach.
// A candidate that fails any step is refused with the reason; the first one that passes is planned.
#include <optional>
#include <string>
#include <vector>

#include "calib/kinematics/arm_model.hpp"
#include "calib/task/pick_place_config.hpp"

namespace grconv::task {

struct CameraGrasp {
  double u = 0, v = 0;  // px
  double angle = 0;     // rad, image angle (anticlockwise on screen)
  double quality = 0;
  Eigen::Vector3d p_camera = Eigen::Vector3d::Zero();  // surface point at the grasp centre, camera frame (m)
  bool depth_valid = false;
};

struct GraspPlan {
  int index = -1;                     // which candidate
  Eigen::Vector3d surface_base;       // the observed surface point in the base frame
  Eigen::Isometry3d grasp, pregrasp;  // TCP poses, base frame
  Eigen::Isometry3d place, place_hover;
  double yaw = 0;                            // closing axis about base z (rad)
  std::vector<kin::JointVector> approach;    // pre-grasp … grasp (the lift runs it backwards)
  std::vector<kin::JointVector> place_path;  // place hover … place
  int ik_iterations = 0;                     // summed over every solve of this plan
};

struct Refusal {
  int index;
  std::string reason;
};

struct PlanResult {
  std::optional<GraspPlan> plan;
  std::vector<Refusal> refused;
};

class GraspPlanner {
 public:
  explicit GraspPlanner(const PickPlaceConfig& config);

  PlanResult plan(const std::vector<CameraGrasp>& grasps, const kin::JointVector& current) const;

  // The TCP pose for one candidate (no IK); throws grconv::Error with the refusal reason.
  Eigen::Isometry3d grasp_pose(const CameraGrasp& g, double* yaw = nullptr, Eigen::Vector3d* surface = nullptr) const;

  // Joint waypoints for a straight TCP line from (from, q_from) to `to` (same orientation): IK at the end
  // seeded from q_from, bisected until interpolating the joints keeps the TCP within config.straightness_m
  // of the line. nullopt with `why` set when a point is unreachable or the line cannot be kept straight.
  std::optional<std::vector<kin::JointVector>> straight_line(const Eigen::Isometry3d& from,
                                                             const kin::JointVector& q_from,
                                                             const Eigen::Isometry3d& to, std::string& why,
                                                             int* iterations = nullptr) const;

  const kin::ArmModel& arm() const { return arm_; }
  const PickPlaceConfig& config() const { return config_; }

 private:
  std::optional<GraspPlan> plan_one(const CameraGrasp& g, int index, const kin::JointVector& current,
                                    std::string& why) const;
  bool bisect(const Eigen::Isometry3d& a, const kin::JointVector& qa, const Eigen::Isometry3d& b,
              const kin::JointVector& qb, int depth, std::vector<kin::JointVector>& out, std::string& why,
              int* iterations) const;

  PickPlaceConfig config_;
  kin::ArmModel arm_;
};

}  // namespace grconv::task
