#include "calib/task/pick_place.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "calib/kinematics/forward.hpp"
#include "model/base/error.hpp"

namespace grconv::task {
namespace {

std::string pose_text(const Eigen::Isometry3d& t, double yaw) {
  char buf[128];
  const Eigen::Vector3d p = t.translation();
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f) m, yaw %.1f deg", p.x(), p.y(), p.z(),
                yaw * 180.0 / std::numbers::pi);
  return buf;
}

}  // namespace

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::waiting: return "waiting";
    case Stage::home: return "home";
    case Stage::wait_for_grasp: return "wait_for_grasp";
    case Stage::pregrasp: return "pregrasp";
    case Stage::descend: return "descend";
    case Stage::close: return "close";
    case Stage::lift: return "lift";
    case Stage::place: return "place";
    case Stage::open: return "open";
    case Stage::retreat: return "retreat";
    case Stage::done: return "done";
    case Stage::hold: return "hold";
    case Stage::fault: return "fault";
  }
  return "?";
}

PickPlaceMachine::PickPlaceMachine(const PickPlaceConfig& config)
    : config_(config),
      planner_(config),
      limits_(kin::limits_of(planner_.arm(), config.speed_scale, config.max_accel_rad_s2)) {
  if (!planner_.arm().within_limits(config.home_rad)) throw Error("config: 'home_rad' is outside the joint limits");
  gripper_target_ = config.gripper_open;
  out_.gripper_position = config.gripper_open;
  out_.gripper_force = config.gripper_force;
}

std::vector<ControlEvent> PickPlaceMachine::take_events() {
  std::vector<ControlEvent> e;
  e.swap(events_);
  return e;
}

void PickPlaceMachine::event(const ControlInputs& in, std::string text) {
  events_.push_back({in.now_s, stage_, std::move(text)});
}

bool PickPlaceMachine::is_motion(Stage s) const {
  return s == Stage::home || s == Stage::pregrasp || s == Stage::descend || s == Stage::lift || s == Stage::place ||
         s == Stage::retreat;
}

void PickPlaceMachine::enter(Stage s, const ControlInputs& in) {
  stage_ = s;
  stage_t0_ = in.now_s;
  out_.stage = s;
}

void PickPlaceMachine::fault(const std::string& reason, const ControlInputs& in) {
  fault_reason_ = reason;
  enter(Stage::fault, in);
  event(in, "FAULT: " + reason + "; holding position");
  // Hold where the arm is when we can see it, else at the last command.
  if (in.have_joints && in.joints_age_s <= config_.joint_state_timeout_s) out_.q_command = in.q;
}

void PickPlaceMachine::start_motion(Stage s, std::vector<kin::JointVector> waypoints, const ControlInputs& in) {
  waypoints.insert(waypoints.begin(), in.q);
  try {
    trajectory_ = kin::JointTrajectory::plan(waypoints, limits_);
  } catch (const Error& e) {
    fault(std::string(stage_name(s)) + ": " + e.what(), in);
    return;
  }
  stage_waypoints_ = std::move(waypoints);
  enter(s, in);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s: %zu waypoints, %.2f s", stage_name(s), stage_waypoints_.size(),
                trajectory_.duration());
  event(in, buf);
}

void PickPlaceMachine::start_gripper(Stage s, double target, const ControlInputs& in) {
  enter(s, in);
  if (target != gripper_target_ || out_.gripper_command_id == 0) ++out_.gripper_command_id;
  gripper_target_ = target;
  out_.gripper_position = target;
  out_.send_gripper = true;
  event(in, std::string(s == Stage::close ? "close gripper" : "open gripper"));
}

void PickPlaceMachine::begin_stage(Stage s, const ControlInputs& in) {
  const GraspPlan* p = plan_ ? &*plan_ : nullptr;
  switch (s) {
    case Stage::home: start_motion(s, {config_.home_rad}, in); break;
    case Stage::pregrasp: start_motion(s, {p->approach.front()}, in); break;
    case Stage::descend: start_motion(s, {p->approach.begin() + 1, p->approach.end()}, in); break;
    case Stage::close: start_gripper(s, config_.gripper_closed, in); break;
    case Stage::lift: start_motion(s, {p->approach.rbegin() + 1, p->approach.rend()}, in); break;
    case Stage::place: start_motion(s, {p->place_path.begin(), p->place_path.end()}, in); break;
    case Stage::open: start_gripper(s, config_.gripper_open, in); break;
    case Stage::retreat: {
      std::vector<kin::JointVector> w(p->place_path.rbegin() + 1, p->place_path.rend());
      w.push_back(config_.home_rad);
      start_motion(s, std::move(w), in);
      break;
    }
    default: enter(s, in); break;
  }
}

void PickPlaceMachine::advance(const ControlInputs& in) {
  switch (stage_) {
    case Stage::home:
      enter(Stage::wait_for_grasp, in);
      event(in, "at home: waiting for a grasp");
      break;
    case Stage::pregrasp: begin_stage(Stage::descend, in); break;
    case Stage::descend: {
      const Eigen::Isometry3d tool = kin::forward_kinematics(planner_.arm(), in.q);
      const double mm = (tool.translation() - plan_->grasp.translation()).norm() * 1e3;
      const double deg = kin::rotation_angle(tool.linear(), plan_->grasp.linear()) * 180.0 / std::numbers::pi;
      stats_.grasp_error_mm = mm;
      stats_.grasp_error_deg = deg;
      char buf[96];
      std::snprintf(buf, sizeof buf, "at the grasp: %.2f mm, %.2f deg from the target", mm, deg);
      event(in, buf);
      begin_stage(Stage::close, in);
      break;
    }
    case Stage::close: begin_stage(Stage::lift, in); break;
    case Stage::lift: begin_stage(Stage::place, in); break;
    case Stage::place: begin_stage(Stage::open, in); break;
    case Stage::open: begin_stage(Stage::retreat, in); break;
    case Stage::retreat: {
      ++stats_.cycles_done;
      stats_.last_cycle_s = in.now_s - cycle_t0_;
      char buf[96];
      std::snprintf(buf, sizeof buf, "pick-and-place %d done in %.2f s", stats_.cycles_done, stats_.last_cycle_s);
      event(in, buf);
      if (config_.cycles > 0 && stats_.cycles_done >= config_.cycles) {
        enter(Stage::done, in);
        event(in, "finished");
      } else {
        enter(Stage::wait_for_grasp, in);
      }
      break;
    }
    default: break;
  }
}

void PickPlaceMachine::try_plan(const ControlInputs& in) {
  if (!in.grasps || (planned_any_frame_ && in.grasp_frame == planned_frame_)) return;
  planned_any_frame_ = true;
  planned_frame_ = in.grasp_frame;
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r = planner_.plan(*in.grasps, in.q);
  stats_.last_plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (const Refusal& f : r.refused) {
    ++stats_.grasps_refused;
    event(in,
          "frame " + std::to_string(in.grasp_frame) + ": refused grasp " + std::to_string(f.index) + ": " + f.reason);
  }
  if (!r.plan) {
    ++stats_.frames_without_grasp;
    event(in, "frame " + std::to_string(in.grasp_frame) + ": no reachable grasp among " +
                  std::to_string(in.grasps->size()) + "; waiting for the next frame");
    return;
  }
  plan_ = std::move(r.plan);
  const CameraGrasp& g = (*in.grasps)[static_cast<size_t>(plan_->index)];
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "frame %llu: grasp %d (q %.3f, pixel (%.1f, %.1f), camera (%.3f, %.3f, %.3f) m) → base %s; IK "
                "solved (%d iterations, %.1f ms)",
                static_cast<unsigned long long>(in.grasp_frame), plan_->index, g.quality, g.u, g.v, g.p_camera.x(),
                g.p_camera.y(), g.p_camera.z(), pose_text(plan_->grasp, plan_->yaw).c_str(), plan_->ik_iterations,
                stats_.last_plan_ms);
  event(in, buf);
  cycle_t0_ = in.now_s;
  begin_stage(Stage::pregrasp, in);
}

const ControlOutputs& PickPlaceMachine::step(const ControlInputs& in) {
  out_.send_joints = false;
  out_.send_gripper = false;
  const bool joints_fresh = in.have_joints && in.joints_age_s <= config_.joint_state_timeout_s && in.q.allFinite();
  const bool grasps_fresh = in.have_grasps && in.grasps_age_s <= config_.grasp_timeout_s;
  const bool fresh = joints_fresh && grasps_fresh;

  // Before the first fresh joint state there is nothing safe to command.
  if (!have_command_) {
    if (!joints_fresh) return out_;
    out_.q_command = in.q;
    have_command_ = true;
  }

  if (stage_ == Stage::fault || stage_ == Stage::done) {
    out_.send_joints = out_.send_gripper = true;
    return out_;
  }

  if (stage_ != Stage::hold && stage_ != Stage::waiting && !fresh) {
    held_stage_ = stage_;
    hold_elapsed_ = in.now_s - stage_t0_;
    enter(Stage::hold, in);
    ++stats_.holds;
    fresh_since_ = -1;
    if (joints_fresh) out_.q_command = in.q;  // stop where the arm is
    event(in, std::string("watchdog: ") + (joints_fresh ? "" : "joint states stale; ") +
                  (grasps_fresh ? "" : "grasps stale; ") + "holding (interrupted " + stage_name(held_stage_) + ")");
  }

  switch (stage_) {
    case Stage::waiting:
      if (!joints_fresh) return out_;  // nothing sent: an old measurement is no position to hold
      out_.q_command = in.q;
      if (fresh) {
        event(in, "inputs fresh: homing");
        out_.send_gripper = true;  // open the gripper on the way home
        begin_stage(Stage::home, in);
      }
      break;
    case Stage::hold:
      if (!fresh) {
        fresh_since_ = -1;
        break;
      }
      if (fresh_since_ < 0) fresh_since_ = in.now_s;
      if (in.now_s - fresh_since_ >= config_.resume_after_s) {
        event(in, std::string("watchdog: inputs fresh again; resuming ") + stage_name(held_stage_));
        if (is_motion(held_stage_)) {
          // Re-plan from where the arm is through the waypoints it had not reached yet.
          std::vector<kin::JointVector> rest;
          const size_t next = trajectory_.next_waypoint(hold_elapsed_);
          for (size_t i = std::max<size_t>(next, 1); i < stage_waypoints_.size(); ++i)
            rest.push_back(stage_waypoints_[i]);
          if (rest.empty()) rest.push_back(stage_waypoints_.back());
          start_motion(held_stage_, std::move(rest), in);
        } else if (held_stage_ == Stage::close || held_stage_ == Stage::open) {
          start_gripper(held_stage_, gripper_target_, in);
        } else {
          enter(held_stage_, in);
        }
      }
      break;
    case Stage::wait_for_grasp: try_plan(in); break;
    default: break;
  }

  if (is_motion(stage_)) {
    const double t = in.now_s - stage_t0_;
    kin::JointVector qd, qdd;
    trajectory_.sample(t, out_.q_command, qd, qdd);
    if (t >= trajectory_.duration()) {
      const double err = (in.q - trajectory_.goal()).cwiseAbs().maxCoeff();
      if (err <= config_.settle_rad) {
        advance(in);
      } else if (t > trajectory_.duration() + config_.settle_timeout_s) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "%s did not settle: %.4f rad from its goal %.1f s after the trajectory ended",
                      stage_name(stage_), err, config_.settle_timeout_s);
        fault(buf, in);
      }
    }
  } else if (stage_ == Stage::close || stage_ == Stage::open) {
    const double t = in.now_s - stage_t0_;
    const bool state_fresh = in.have_gripper && in.gripper_age_s <= config_.grasp_timeout_s;
    const bool reached = state_fresh && std::abs(in.gripper_position - gripper_target_) <= config_.gripper_tolerance;
    const bool stopped = state_fresh && !in.gripper_moving && t >= 0.5;  // closed on an object
    if ((t >= 0.1 && (reached || stopped)) || t >= config_.gripper_timeout_s) {
      if (!state_fresh) event(in, "gripper state unknown: continuing after the gripper timeout");
      advance(in);
    }
  }

  if (stage_ != Stage::fault && !planner_.arm().within_limits(out_.q_command))
    fault("command outside the joint limits", in);
  out_.send_joints = true;
  out_.send_gripper = out_.send_gripper || stage_ != Stage::waiting;
  out_.stage = stage_;
  return out_;
}

}  // namespace grconv::task
