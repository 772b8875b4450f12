#pragma once
// The arm's tour of the calibration stations as an explicit state machine, free of any transport (the caller feeds
// it the measured joints and their age once per control period and sends what it returns), with the safety of
// pick-and-place (calib/task/pick_place.hpp):
//   waiting → move(i) → settle(i) → capture(i) → move(i+1) … → return → done, plus hold and fault.
// Every motion is a JointTrajectory within the joint position, speed and acceleration limits, from the measured
// joints. A station is settled when every measured joint is within settle_rad of it and slower than still_rad_s
// for still_s; then the machine asks for a frame (capture_requested, with the measured joints at that moment) and
// waits, holding the station, until the caller reports the capture done. Nothing is commanded before a fresh
// joint state; stale joints (older than joint_state_timeout_s) hold the last command and resume, re-planned from
// where the arm is, after resume_after_s of fresh ones. A station not settled within settle_timeout_s after its
// trajectory, or a command outside the limits, is a fault: the arm holds and the machine stops.
#include <string>
#include <vector>

#include "calib/cell/cell_config.hpp"
#include "calib/kinematics/trajectory.hpp"

namespace grconv::cell {

enum class TourStage { waiting, move, settle, capture, back, done, hold, fault };
const char* tour_stage_name(TourStage s);

struct TourInputs {
  double now_s = 0;  // monotonic
  bool have_joints = false;
  kin::JointVector q = kin::JointVector::Zero();
  double joints_age_s = 1e9;
  bool capture_done = false;  // the frame for the requested station has been taken (or given up)
};

struct TourOutputs {
  bool send_joints = false;
  kin::JointVector q_command = kin::JointVector::Zero();
  bool capture_requested = false;                         // true in the period the station settled
  int station = -1;                                       // the station being visited
  kin::JointVector q_settled = kin::JointVector::Zero();  // measured when it settled
  TourStage stage = TourStage::waiting;
};

struct TourEvent {
  double t_s;
  std::string text;
};

class StationTour {
 public:
  // Throws grconv::Error when a station is outside the limits.
  StationTour(const kin::ArmModel& arm, const CellConfig& config, std::vector<kin::JointVector> stations);

  const TourOutputs& step(const TourInputs& in);
  // Ends the tour early (the board is not visible, …): the arm goes back to where it started.
  void finish_early(const TourInputs& in, const std::string& why);

  TourStage stage() const { return stage_; }
  bool finished() const { return stage_ == TourStage::done || stage_ == TourStage::fault; }
  bool faulted() const { return stage_ == TourStage::fault; }
  const std::string& fault_reason() const { return fault_reason_; }
  int holds() const { return holds_; }
  std::vector<TourEvent> take_events();

 private:
  void start_motion(TourStage s, const kin::JointVector& goal, const TourInputs& in);
  void enter(TourStage s, const TourInputs& in);
  void fault(const std::string& why, const TourInputs& in);
  void event(const TourInputs& in, std::string text);
  void next_station(const TourInputs& in);

  kin::ArmModel arm_;
  CellConfig config_;
  kin::JointLimits limits_;
  std::vector<kin::JointVector> stations_;
  kin::JointVector start_q_ = kin::JointVector::Zero();
  kin::JointVector goal_ = kin::JointVector::Zero();
  kin::JointVector last_q_ = kin::JointVector::Zero();
  double last_q_t_ = -1;
  double still_since_ = -1;
  kin::JointTrajectory trajectory_;
  TourStage stage_ = TourStage::waiting, held_stage_ = TourStage::waiting;
  double stage_t0_ = 0, fresh_since_ = -1;
  int station_ = -1;
  int holds_ = 0;
  bool have_command_ = false;
  std::string fault_reason_;
  TourOutputs out_;
  std::vector<TourEvent> events_;
};

}  // namespace grconv::cell
