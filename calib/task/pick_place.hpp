#pragma once
// The pick-and-place task as an explicit state machine, free of any transport: the caller feeds it the
// newest joint state, grasp array and gripper state with their ages once per control period, and sends
// what it returns. Stages follow the paper's loop (docs/contract.md, "The reference implementation"):
//   waiting → home → wait_for_grasp → pregrasp → descend → close → lift → place → open → retreat → (home) …
// Every motion is a JointTrajectory within the joint position and speed limits, started from the measured
// joints. Safety: nothing is commanded before a fresh joint state arrives; when the joint states or the
// grasps go stale (older than their timeouts) the machine holds — it commands the measured position at
// that moment (the last command if the joints themselves are stale) — and resumes, re-planned from where
// the arm is, once both are fresh again for resume_after_s. A motion that does not settle, or any plan
// that would leave the limits, is a fault: the arm holds and the machine stops.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "calib/kinematics/trajectory.hpp"
#include "calib/task/grasp_plan.hpp"
#include "calib/task/pick_place_config.hpp"

namespace grconv::task {

enum class Stage {
  waiting,
  home,
  wait_for_grasp,
  pregrasp,
  descend,
  close,
  lift,
  place,
  open,
  retreat,
  done,
  hold,
  fault
};
const char* stage_name(Stage s);

struct ControlInputs {
  double now_s = 0;  // monotonic clock
  bool have_joints = false;
  kin::JointVector q = kin::JointVector::Zero();  // measured, the controlled limb in s0 … w2 order
  double joints_age_s = 1e9;
  bool have_grasps = false;
  double grasps_age_s = 1e9;
  uint64_t grasp_frame = 0;                          // a new number means a new array
  const std::vector<CameraGrasp>* grasps = nullptr;  // best first
  bool have_gripper = false;
  double gripper_position = 0;  // 0 closed … 100 open
  bool gripper_moving = false;
  double gripper_age_s = 1e9;
};

struct ControlOutputs {
  bool send_joints = false;
  kin::JointVector q_command = kin::JointVector::Zero();
  bool send_gripper = false;
  double gripper_position = 100, gripper_force = 40;
  uint32_t gripper_command_id = 0;  // increments with every new gripper target
  Stage stage = Stage::waiting;
};

struct ControlEvent {
  double t_s;
  Stage stage;
  std::string text;
};

struct ControlStats {
  int cycles_done = 0;
  int grasps_refused = 0;
  int frames_without_grasp = 0;
  int holds = 0;
  double last_plan_ms = 0;    // grasp selection + IK of the last plan
  double last_cycle_s = 0;    // pre-grasp start → retreat done
  double grasp_error_mm = 0;  // measured TCP vs the planned grasp pose when the gripper starts closing
  double grasp_error_deg = 0;
};

class PickPlaceMachine {
 public:
  explicit PickPlaceMachine(const PickPlaceConfig& config);

  const ControlOutputs& step(const ControlInputs& in);

  Stage stage() const { return stage_; }
  bool finished() const { return stage_ == Stage::done || stage_ == Stage::fault; }
  bool faulted() const { return stage_ == Stage::fault; }
  const std::string& fault_reason() const { return fault_reason_; }
  const std::optional<GraspPlan>& plan() const { return plan_; }
  const ControlStats& stats() const { return stats_; }
  const kin::JointTrajectory& trajectory() const { return trajectory_; }
  const GraspPlanner& planner() const { return planner_; }
  // Log lines since the last call (stage changes, grasp choices and refusals, holds, faults).
  std::vector<ControlEvent> take_events();

 private:
  bool is_motion(Stage s) const;
  void enter(Stage s, const ControlInputs& in);
  void start_motion(Stage s, std::vector<kin::JointVector> waypoints, const ControlInputs& in);
  void start_gripper(Stage s, double target, const ControlInputs& in);
  void begin_stage(Stage s, const ControlInputs& in);  // plans stage s from the measured joints
  void advance(const ControlInputs& in);               // the stage after the current one
  void fault(const std::string& reason, const ControlInputs& in);
  void event(const ControlInputs& in, std::string text);
  void try_plan(const ControlInputs& in);

  PickPlaceConfig config_;
  GraspPlanner planner_;
  kin::JointLimits limits_;
  Stage stage_ = Stage::waiting;
  Stage held_stage_ = Stage::waiting;  // the stage a hold interrupted
  double stage_t0_ = 0;
  double hold_elapsed_ = 0;  // how far into its trajectory the held stage was
  double fresh_since_ = -1;  // while holding: since when both inputs are fresh
  kin::JointTrajectory trajectory_;
  std::vector<kin::JointVector> stage_waypoints_;  // the current motion's waypoints, for re-planning
  double gripper_target_ = 100;
  std::optional<GraspPlan> plan_;
  uint64_t planned_frame_ = 0;
  bool planned_any_frame_ = false;
  double cycle_t0_ = 0;
  std::string fault_reason_;
  ControlOutputs out_;
  bool have_command_ = false;
  ControlStats stats_;
  std::vector<ControlEvent> events_;
};

}  // namespace grconv::task
