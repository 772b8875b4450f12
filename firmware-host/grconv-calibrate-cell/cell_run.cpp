#include "grconv-calibrate-cell/cell_run.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "calib/calib_file.hpp"
#include "calib/cell/cell_solve.hpp"
#include "calib/cell/station_tour.hpp"
#include "calib/cell/stations.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/kinematics/forward.hpp"
#include "calib/task/demo_scene.hpp"
#include "common/camera_sources.hpp"
#include "common/stop_signal.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/dds/dds.hpp"
#include "grconv-calibrate-cell/station_camera.hpp"
#include "grconv-controller/arm_joints.hpp"
#include "grconv-controller/make_robot.hpp"
#include "model/base/error.hpp"
#include "model/base/scene_camera.hpp"

namespace grconv::cell {
namespace {

constexpr int kWritten = 0, kTimeout = 2, kFault = 3, kRefused = 4;

// The clock of ArmState's stamps (drivers/robot/robot_interface.hpp: reception on CLOCK_MONOTONIC): joint ages
// are measured on it, in one place.
int64_t arm_clock_ns() { return dds::monotonic_ns(); }

void log(double t, const std::string& text) { std::fprintf(stderr, "[calibrate %8.3f] %s\n", t, text.c_str()); }

std::string vec(const Eigen::Vector3d& v, double scale = 1) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", v.x() * scale, v.y() * scale, v.z() * scale);
  return buf;
}

Eigen::Isometry3d camera_guess(const RunOptions& o) {
  if (!o.camera_guess.empty() && !o.scene_camera.empty())
    throw Error("give --camera-guess or --scene-camera, not both");
  if (!o.camera_guess.empty()) return calib::read_hand_eye(o.camera_guess);
  if (!o.scene_camera.empty())
    return task::base_T_camera_of(synth::read_scene_camera(o.scene_camera), task::demo_base_T_table());
  return task::demo_base_T_camera();
}

struct Captured {
  int station;
  kin::JointVector q;
  std::vector<cv::Point2f> corners;
};

class CellRun {
 public:
  explicit CellRun(const RunOptions& o)
      : o_(o),
        arm_(kin::baxter_arm(o.limb, o.hand_to_tip_m > 0 ? o.hand_to_tip_m : kin::kElectricGripperTip)),
        participant_(o.domain >= 0 ? static_cast<uint32_t>(o.domain) : dds::default_domain()) {}

  int run() {
    o_.cell.validate();
    const Eigen::Isometry3d guess = camera_guess(o_);
    camera::SourceOptions so;
    so.rate_hz = 30;
    so.dds_domain = o_.domain;
    add_linked_camera_sources();
    camera_ = std::make_unique<StationCamera>(camera::open_source(o_.source, so), o_.cell.board);
    std::fprintf(stderr, "[calibrate] camera: %s\n", camera_->describe().c_str());
    if (!camera_->wait_first_frame(o_.first_frame_timeout_s, intrinsics_))
      throw Error("no frame from " + o_.source + " within " +
                  std::to_string(static_cast<int>(o_.first_frame_timeout_s)) +
                  " s (the ros2: and ros1: sources need colour, aligned depth and camera info)");
    if (!o_.intrinsics.empty()) intrinsics_ = calib::read_intrinsics(o_.intrinsics);
    intrinsics_.validate();
    std::fprintf(stderr, "[calibrate] intrinsics: %dx%d fx %.2f fy %.2f cx %.2f cy %.2f (%s)\n", intrinsics_.width,
                 intrinsics_.height, intrinsics_.fx, intrinsics_.fy, intrinsics_.cx, intrinsics_.cy,
                 o_.intrinsics.empty() ? "from the camera" : o_.intrinsics.c_str());

    robot_ = controller::make_robot(o_.joint_sink, participant_, {o_.limb, o_.can_config, o_.robot_namespace});
    // The limb's joints only: the tour moves the arm and leaves the gripper alone.
    controller::configure_arm(*robot_, arm_, /*gripper=*/false);
    robot_->activate();
    std::fprintf(stderr, "[calibrate] arm: %s (%s)\n", robot_->name(), o_.joint_sink.c_str());
    const int code = tour(guess);
    finish_arm();
    if (code != kWritten) {
      summary(code == kRefused ? "refused" : code == kTimeout ? "timeout" : "fault", nullptr);
      return code;
    }
    return solve_and_write();
  }

 private:
  // Waits for a fresh joint state, plans the stations from it, and drives the tour. Returns kWritten when the
  // tour completed (captures in captured_), else the exit status.
  int tour(const Eigen::Isometry3d& guess) {
    const auto start = std::chrono::steady_clock::now();
    const auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
    while (!fresh()) {
      if (!robot_->read(arm_clock_ns(), state_)) return arm_fault(robot_->fault());
      drain();
      if (program::stop_requested()) return kFault;
      if (now_s() > 5.0) throw Error("no joint state from the arm within 5 s");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    StationPlan plan;
    try {
      plan = plan_stations(arm_, guess, intrinsics_, o_.cell, controller::joint_vector(state_.q));
    } catch (const Error& e) {
      log(now_s(), std::string("REFUSED before moving: ") + e.what());
      refusal_ = e.what();
      return kRefused;
    }
    planned_spread_ = plan.spread;
    log(now_s(), std::to_string(plan.stations.size()) + " stations (" + std::to_string(plan.candidates_tried) +
                     " poses tried); board rotation spread " + plan.spread.describe());
    std::vector<kin::JointVector> qs;
    for (size_t i = 0; i < plan.stations.size(); ++i) {
      qs.push_back(plan.stations[i].q);
      log(now_s(),
          "station " + std::to_string(i) + ": tool at " + vec(plan.stations[i].base_T_tool.translation()) + " m");
    }
    StationTour tour(arm_, o_.cell, qs);
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / o_.rate_hz));
    auto next = std::chrono::steady_clock::now();
    double requested_at = -1;
    int misses_in_a_row = 0;
    TourInputs in;
    while (!tour.finished()) {
      if (program::stop_requested()) {
        log(now_s(), "stopped by a signal: no file");
        return kFault;
      }
      if (o_.timeout_s > 0 && now_s() > o_.timeout_s) {
        log(now_s(), "timeout: " + std::to_string(o_.timeout_s) + " s without finishing (stage " +
                         tour_stage_name(tour.stage()) + "); no file");
        return kTimeout;
      }
      if (!robot_->read(arm_clock_ns(), state_)) return arm_fault(robot_->fault());
      in.now_s = now_s();
      in.have_joints = state_.have_joints;
      in.q = state_.have_joints ? controller::joint_vector(state_.q) : kin::JointVector::Zero();
      in.joints_age_s = static_cast<double>(arm_clock_ns() - state_.joints_ns) * 1e-9;
      in.capture_done = false;
      if (requested_at >= 0) {
        if (auto f = camera_->take()) {
          in.capture_done = true;
          requested_at = -1;
          on_frame(*f, in, misses_in_a_row);
        } else if (in.now_s - requested_at > o_.cell.capture_timeout_s) {
          camera_->cancel();
          in.capture_done = true;
          requested_at = -1;
          skipped_.push_back(pending_station_);
          ++misses_in_a_row;
          log(in.now_s, "station " + std::to_string(pending_station_) + ": no frame from the camera within " +
                            std::to_string(o_.cell.capture_timeout_s) + " s, skipped");
        }
      }
      const TourOutputs& out = tour.step(in);
      if (requested_at >= 0 && out.stage != TourStage::capture) {  // a hold interrupted the capture: settle again
        camera_->cancel();
        requested_at = -1;
      }
      if (out.capture_requested) {
        pending_station_ = out.station;
        pending_q_ = out.q_settled;
        requested_at = in.now_s;
        camera_->request(out.station, clock::monotonic_ns() + static_cast<int64_t>(o_.cell.capture_delay_s * 1e9));
      }
      if (captured_.empty() && misses_in_a_row >= o_.cell.give_up_after && !giving_up_) {
        giving_up_ = true;
        refusal_ = "board not visible: not found at the first " + std::to_string(misses_in_a_row) +
                   " stations; is it on the gripper, facing the camera, the size given (--board, --square)?";
        tour.finish_early(in, refusal_);
      }
      if (out.send_joints) {
        command_.send_joints = true;
        controller::set_joints(command_.q, out.q_command);
        try {
          robot_->write(command_, arm_clock_ns());
        } catch (const Error& e) {
          return arm_fault(e.what());
        }
      }
      drain(tour);
      next += period;
      std::this_thread::sleep_until(next);
    }
    drain(tour);
    holds_ = tour.holds();
    if (tour.faulted()) {
      refusal_ = tour.fault_reason();
      return kFault;
    }
    if (giving_up_) {
      log(now_s(), "REFUSED: " + refusal_ + "; no file");
      return kRefused;
    }
    return kWritten;
  }

  void on_frame(const StationFrame& f, const TourInputs& in, int& misses_in_a_row) {
    const double moved = (in.q - pending_q_).cwiseAbs().maxCoeff();
    if (!f.found) {
      skipped_.push_back(f.station);
      ++misses_in_a_row;
      log(in.now_s, "station " + std::to_string(f.station) + ": board not found in the frame, skipped");
      return;
    }
    if (moved > 2 * o_.cell.settle_rad) {
      skipped_.push_back(f.station);
      log(in.now_s, "station " + std::to_string(f.station) + ": the arm moved during the capture (" +
                        std::to_string(moved) + " rad), skipped");
      return;
    }
    misses_in_a_row = 0;
    captured_.push_back({f.station, pending_q_, f.corners});
    log(in.now_s,
        "station " + std::to_string(f.station) + ": board found (" + std::to_string(f.corners.size()) + " corners)");
  }

  int solve_and_write() {
    std::vector<calib::HandEyeStation> stations;
    std::vector<std::vector<cv::Point2f>> views;
    for (const Captured& c : captured_) {
      stations.push_back(
          {kin::forward_kinematics(arm_, c.q), calib::board_pose(c.corners, o_.cell.board, intrinsics_), c.corners});
      views.push_back(c.corners);
    }
    std::string skipped;
    for (int s : skipped_) skipped += (skipped.empty() ? "" : ", ") + std::to_string(s);
    std::fprintf(stderr, "[calibrate] board found at %zu station(s)%s%s\n", captured_.size(),
                 skipped.empty() ? "" : "; skipped: ", skipped.c_str());
    nlohmann::json intrinsics_moved;
    if (o_.refine_intrinsics && views.size() >= 3) {
      const calib::IntrinsicsResult r = calib::calibrate_intrinsics(views, o_.cell.board,
                                                                    cv::Size(intrinsics_.width, intrinsics_.height));
      intrinsics_moved = {{"fx_px", r.camera.fx - intrinsics_.fx},
                          {"fy_px", r.camera.fy - intrinsics_.fy},
                          {"cx_px", r.camera.cx - intrinsics_.cx},
                          {"cy_px", r.camera.cy - intrinsics_.cy},
                          {"rms_reprojection_px", r.rms_px}};
      std::fprintf(stderr,
                   "[calibrate] refined intrinsics moved fx %+.2f fy %+.2f cx %+.2f cy %+.2f px (rms %.3f px)\n",
                   r.camera.fx - intrinsics_.fx, r.camera.fy - intrinsics_.fy, r.camera.cx - intrinsics_.cx,
                   r.camera.cy - intrinsics_.cy, r.rms_px);
      intrinsics_ = r.camera;
      if (!o_.intrinsics_out.empty()) {
        calib::write_intrinsics(o_.intrinsics_out, r);
        std::fprintf(stderr, "[calibrate] wrote the refined intrinsics to %s\n", o_.intrinsics_out.c_str());
      }
      for (size_t i = 0; i < stations.size(); ++i)
        stations[i].camera_T_board = calib::board_pose(stations[i].corners, o_.cell.board, intrinsics_);
    }
    CellSolution sol;
    try {
      sol = solve_cell(stations, intrinsics_, o_.cell, o_.method);
    } catch (const Error& e) {
      refusal_ = e.what();
      std::fprintf(stderr, "[calibrate] REFUSED: %s; no file\n", e.what());
      summary("refused", nullptr);
      return kRefused;
    }
    sol.fit.camera_id = o_.camera_id;
    const Eigen::Vector3d t = sol.fit.base_T_camera.translation();
    std::fprintf(stderr,
                 "[calibrate] camera in base: t %s m; method %s + refinement; solve set %zu stations, reprojection "
                 "%.3f px; held out %d: RMS %.3f mm %.4f° (max %.3f mm %.4f°), reprojection %.3f px\n",
                 vec(t).c_str(), calib::method_name(sol.fit.method).c_str(), sol.solve_indices.size(),
                 sol.fit.reprojection_rms_px, sol.held_out.stations, sol.held_out.rms_mm, sol.held_out.rms_deg,
                 sol.held_out.max_mm, sol.held_out.max_deg, sol.held_out.reprojection_rms_px);
    nlohmann::json extra = {
        {"calibration",
         {{"program", "grconv-calibrate-cell"},
          {"source", o_.source},
          {"stations_planned", o_.cell.stations},
          {"stations_with_board", static_cast<int>(captured_.size())},
          {"stations_skipped", skipped_},
          {"solve_stations", static_cast<int>(sol.solve_indices.size())},
          {"held_out",
           {{"stations", sol.held_out.stations},
            {"rms_mm", sol.held_out.rms_mm},
            {"max_mm", sol.held_out.max_mm},
            {"rms_deg", sol.held_out.rms_deg},
            {"max_deg", sol.held_out.max_deg},
            {"reprojection_rms_px", sol.held_out.reprojection_rms_px}}},
          {"rotation_spread_deg",
           {{"principal", {sol.spread.principal_deg[0], sol.spread.principal_deg[1], sol.spread.principal_deg[2]}},
            {"max_pair", sol.spread.max_pair_deg}}},
          {"bounds",
           {{"min_stations", o_.cell.min_stations},
            {"min_rotation_spread_deg", o_.cell.min_rotation_spread_deg},
            {"max_residual_mm", o_.cell.max_residual_mm},
            {"max_residual_deg", o_.cell.max_residual_deg}}},
          {"board", {{"cols", o_.cell.board.cols}, {"rows", o_.cell.board.rows}, {"square_m", o_.cell.board.square}}},
          {"limb", std::string(kin::limb_name(o_.limb))},
          {"holds", holds_}}}};
    if (!intrinsics_moved.is_null()) extra["calibration"]["intrinsics_moved"] = intrinsics_moved;
    // Written beside the target and renamed over it: a reader never sees half a file.
    const std::string tmp = o_.out + ".partial";
    calib::write_hand_eye(tmp, sol.fit, extra.dump());
    std::filesystem::rename(tmp, o_.out);
    std::fprintf(stderr, "[calibrate] wrote %s\n", o_.out.c_str());
    summary("written", &sol);
    return kWritten;
  }

  void summary(const char* result, const CellSolution* sol) const {
    nlohmann::json s = {{"result", result},
                        {"stations_with_board", static_cast<int>(captured_.size())},
                        {"stations_skipped", skipped_},
                        {"holds", holds_}};
    if (!refusal_.empty()) s["reason"] = refusal_;
    if (sol) {
      const Eigen::Vector3d t = sol->fit.base_T_camera.translation();
      const Eigen::Quaterniond q(sol->fit.base_T_camera.linear());
      s["out"] = o_.out;
      s["translation_m"] = {t.x(), t.y(), t.z()};
      s["rotation_xyzw"] = {q.x(), q.y(), q.z(), q.w()};
      s["held_out_rms_mm"] = sol->held_out.rms_mm;
      s["held_out_rms_deg"] = sol->held_out.rms_deg;
      s["rotation_spread_deg"] = sol->spread.principal_deg[1];
    }
    std::printf("%s\n", s.dump().c_str());
    std::fflush(stdout);
  }

  bool fresh() const {
    return state_.have_joints &&
           static_cast<double>(arm_clock_ns() - state_.joints_ns) * 1e-9 <= o_.cell.joint_state_timeout_s;
  }

  int arm_fault(const std::string& why) {
    arm_faulted_ = true;
    refusal_ = "arm: " + why;
    std::fprintf(stderr, "[calibrate] arm fault, stopping (nothing more is sent; no file): %s\n", why.c_str());
    return kFault;
  }

  void drain() {
    for (const std::string& e : robot_->drain_events())
      std::fprintf(stderr, "[calibrate] %s: %s\n", robot_->name(), e.c_str());
  }
  void drain(StationTour& tour) {
    for (const TourEvent& e : tour.take_events()) log(e.t_s, e.text);
    drain();
  }

  void finish_arm() {
    drain();
    try {
      robot_->deactivate();
    } catch (const Error&) {
      if (!arm_faulted_) throw;  // after a fault the arm has already halted itself
    }
  }

  RunOptions o_;
  kin::ArmModel arm_;
  const dds::Participant participant_;
  std::unique_ptr<StationCamera> camera_;
  std::unique_ptr<robot::RobotInterface> robot_;  // after the participant: a DDS arm's endpoints belong to it
  calib::CameraIntrinsics intrinsics_;
  robot::ArmState state_;
  robot::ArmCommand command_;
  RotationSpread planned_spread_;
  std::vector<Captured> captured_;
  std::vector<int> skipped_;
  int pending_station_ = -1;
  kin::JointVector pending_q_ = kin::JointVector::Zero();
  int holds_ = 0;
  bool giving_up_ = false, arm_faulted_ = false;
  std::string refusal_;
};

}  // namespace

int run_cell_calibration(const RunOptions& options) { return CellRun(options).run(); }

}  // namespace grconv::cell
