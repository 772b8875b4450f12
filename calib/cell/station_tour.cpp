#include "calib/cell/station_tour.hpp"

#include <cmath>
#include <cstdio>

#include "model/base/error.hpp"

namespace grconv::cell {

const char* tour_stage_name(TourStage s) {
  switch (s) {
    case TourStage::waiting: return "waiting";
    case TourStage::move: return "move";
    case TourStage::settle: return "settle";
    case TourStage::capture: return "capture";
    case TourStage::back: return "back";
    case TourStage::done: return "done";
    case TourStage::hold: return "hold";
    case TourStage::fault: return "fault";
  }
  return "?";
}

StationTour::StationTour(const kin::ArmModel& arm, const CellConfig& config, std::vector<kin::JointVector> stations)
    : arm_(arm),
      config_(config),
      limits_(kin::limits_of(arm, config.speed_scale, config.max_accel_rad_s2)),
      stations_(std::move(stations)) {
  config_.validate();
  for (size_t i = 0; i < stations_.size(); ++i)
    if (!stations_[i].allFinite() || !arm_.within_limits(stations_[i]))
      throw Error("station " + std::to_string(i) + " is outside the joint limits");
}

std::vector<TourEvent> StationTour::take_events() {
  std::vector<TourEvent> e;
  e.swap(events_);
  return e;
}

void StationTour::event(const TourInputs& in, std::string text) { events_.push_back({in.now_s, std::move(text)}); }

void StationTour::enter(TourStage s, const TourInputs& in) {
  stage_ = s;
  stage_t0_ = in.now_s;
  still_since_ = -1;
}

void StationTour::fault(const std::string& why, const TourInputs& in) {
  fault_reason_ = why;
  enter(TourStage::fault, in);
  event(in, "FAULT: " + why + "; holding position");
}

void StationTour::start_motion(TourStage s, const kin::JointVector& goal, const TourInputs& in) {
  goal_ = goal;
  try {
    trajectory_ = kin::JointTrajectory::plan({in.q, goal}, limits_);
  } catch (const Error& e) {
    fault(std::string("cannot plan the motion: ") + e.what(), in);
    return;
  }
  enter(s, in);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: %.2f s (largest joint move %.3f rad)",
                s == TourStage::back ? "back to the start" : ("to station " + std::to_string(station_)).c_str(),
                trajectory_.duration(), (goal - in.q).cwiseAbs().maxCoeff());
  event(in, buf);
}

void StationTour::next_station(const TourInputs& in) {
  ++station_;
  out_.station = station_;
  if (station_ < static_cast<int>(stations_.size())) {
    start_motion(TourStage::move, stations_[static_cast<size_t>(station_)], in);
  } else {
    start_motion(TourStage::back, start_q_, in);
  }
}

void StationTour::finish_early(const TourInputs& in, const std::string& why) {
  if (finished()) return;
  event(in, "stopping the tour: " + why);
  station_ = static_cast<int>(stations_.size());
  out_.station = -1;
  if (in.have_joints && in.joints_age_s <= config_.joint_state_timeout_s) {
    start_motion(TourStage::back, start_q_, in);
  } else {
    held_stage_ = TourStage::back;
    goal_ = start_q_;
    enter(TourStage::hold, in);
  }
}

const TourOutputs& StationTour::step(const TourInputs& in) {
  out_.capture_requested = false;
  const bool fresh = in.have_joints && in.joints_age_s <= config_.joint_state_timeout_s && in.q.allFinite();
  if (stage_ == TourStage::fault || stage_ == TourStage::done) {
    out_.stage = stage_;
    return out_;  // keeps commanding the hold position (send_joints as it was)
  }
  if (stage_ == TourStage::waiting) {
    if (!fresh) return out_;  // nothing sent: an old measurement is no position to hold
    start_q_ = in.q;
    out_.q_command = in.q;
    out_.send_joints = have_command_ = true;
    event(in, "joint state fresh: starting the tour of " + std::to_string(stations_.size()) + " stations");
    next_station(in);
    out_.stage = stage_;
    return out_;
  }
  if (stage_ != TourStage::hold && !fresh) {
    held_stage_ = stage_;
    enter(TourStage::hold, in);
    ++holds_;
    fresh_since_ = -1;
    event(in, std::string("watchdog: joint states stale; holding (interrupted ") + tour_stage_name(held_stage_) +
                  (station_ >= 0 && station_ < static_cast<int>(stations_.size())
                       ? " at station " + std::to_string(station_) + ")"
                       : ")"));
  }

  // Stillness: the measured speed over the periods since the last fresh sample.
  if (fresh) {
    if (last_q_t_ >= 0 && in.now_s > last_q_t_) {
      const double speed = (in.q - last_q_).cwiseAbs().maxCoeff() / (in.now_s - last_q_t_);
      const bool at_goal = (in.q - goal_).cwiseAbs().maxCoeff() <= config_.settle_rad;
      if (speed <= config_.still_rad_s && at_goal) {
        if (still_since_ < 0) still_since_ = in.now_s;
      } else {
        still_since_ = -1;
      }
    }
    last_q_ = in.q;
    last_q_t_ = in.now_s;
  }

  switch (stage_) {
    case TourStage::move:
    case TourStage::back: {
      const double t = in.now_s - stage_t0_;
      trajectory_.sample(t, out_.q_command);
      if (t >= trajectory_.duration()) {
        if (stage_ == TourStage::move) {
          enter(TourStage::settle, in);
        } else {
          event(in, "back at the start");
          enter(TourStage::done, in);
        }
      }
      break;
    }
    case TourStage::settle:
      out_.q_command = goal_;
      if (still_since_ >= 0 && in.now_s - still_since_ >= config_.still_s) {
        out_.q_settled = in.q;
        out_.capture_requested = true;
        char buf[120];
        std::snprintf(buf, sizeof buf, "station %d settled %.2f s after its trajectory (largest offset %.5f rad)",
                      station_, in.now_s - stage_t0_, (in.q - goal_).cwiseAbs().maxCoeff());
        event(in, buf);
        enter(TourStage::capture, in);
      } else if (in.now_s - stage_t0_ > config_.settle_timeout_s) {
        int worst = 0;
        (in.q - goal_).cwiseAbs().maxCoeff(&worst);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "station %d: the arm did not settle within %.2f s (joint %d is %.4f rad from the station)",
                      station_, config_.settle_timeout_s, worst, std::abs(in.q[worst] - goal_[worst]));
        fault(buf, in);
      }
      break;
    case TourStage::capture:
      out_.q_command = goal_;
      if (in.capture_done) next_station(in);
      break;
    case TourStage::hold:
      if (!fresh) {
        fresh_since_ = -1;
        break;
      }
      if (fresh_since_ < 0) fresh_since_ = in.now_s;
      if (in.now_s - fresh_since_ >= config_.resume_after_s) {
        event(in, std::string("watchdog: joint states fresh again; resuming ") + tour_stage_name(held_stage_));
        // Re-plan from where the arm is; a station being settled or captured is settled again.
        const TourStage motion = held_stage_ == TourStage::back ? TourStage::back : TourStage::move;
        start_motion(motion, goal_, in);
      }
      break;
    default: break;
  }
  if (stage_ != TourStage::fault && !arm_.within_limits(out_.q_command)) {
    fault("command outside the joint limits", in);
  }
  out_.stage = stage_;
  return out_;
}

}  // namespace grconv::cell
