// grconv-controller: grasps (rt/grconv/grasps, or rt/<camera>/grconv/grasps with --camera) + the arm's measured state →
// hand-eye → IK → pick-and-place → joint position and gripper commands at a fixed rate. The task logic is
// calib/task/pick_place.hpp; the arm is a robot::RobotInterface chosen by --joint-sink (make_robot.hpp: Baxter's DDS
// topics by default, a real Baxter's ROS 1 topics, CiA 402 drives over CAN); this file is the set-up, the loop (read →
// machine.step → write), the logs and the summary.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "calib/calib_file.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/task/demo_scene.hpp"
#include "calib/task/pick_place.hpp"
#include "common/stop_signal.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "grconv-controller/frame_publisher.hpp"
#include "grconv-controller/grasp_input.hpp"
#include "grconv-controller/arm_joints.hpp"
#include "grconv-controller/make_robot.hpp"
#include "grconv-controller/trajectory_plot.hpp"
#include "model/base/error.hpp"
#include "model/base/scene_camera.hpp"
#if GRCONV_ROS1_VISUALS
#include "drivers/ros1/visuals/ros1_visuals.hpp"
#endif

namespace {

using namespace grconv;

struct Options {
  std::string config, hand_eye, scene_camera, limb, plot;
  std::string joint_sink = "dds", can_config;
  std::string camera, robot_namespace;  // ROS 2 namespaces; "" = the topics without one
  std::string camera_id;                // the camera the calibration is for; "" = the hand-eye file's, else the first
  controller::FramePublisherOptions frames;  // TF and the selected grasp for RViz
  bool ros1_publish = false;                 // the same over ROS 1
  int cycles = -1;
  double rate_hz = 0, timeout_s = 0, grasp_timeout_s = 0;
  int domain = -1;
};

// Latencies: both on CLOCK_REALTIME.
double seconds_since(int64_t then_ns, int64_t now_ns) { return static_cast<double>(now_ns - then_ns) * 1e-9; }

// Ages: a reception time and now, both on this host's CLOCK_MONOTONIC. A reception after now can only be a stamp
// from another clock: it counts as stale (the watchdog holds) rather than as forever fresh.
double age_s(int64_t received_ns, int64_t now_ns) {
  return received_ns > now_ns ? std::numeric_limits<double>::infinity() : seconds_since(received_ns, now_ns);
}

#if GRCONV_ROS1_VISUALS
std::unique_ptr<ros1::FrameVisuals> g_ros1_frames;  // --ros1-publish; released before main returns
#endif

controller::FramePublisherOptions frame_options(const Options& o) {
  controller::FramePublisherOptions f = o.frames;
  f.target_topic = topics::in_namespace(o.camera, topics::kTarget);
  if (o.ros1_publish) {
#if GRCONV_ROS1_VISUALS
    // Lives until main returns: roscpp's latched publishers keep serving late subscribers meanwhile.
    g_ros1_frames = std::make_unique<ros1::FrameVisuals>(ros1::ros1_topic(f.target_topic));
    ros1::FrameVisuals* r = g_ros1_frames.get();
    f.also_transform = [r](const geometry_msgs_msg_dds__TransformStamped_& t) { r->publish_transform(t); };
    f.also_target = [r](const geometry_msgs_msg_dds__PoseStamped_& m) { r->publish_target(m); };
#else
    throw Error("--ros1-publish: this build has no ROS 1 (GRCONV_WITH_ROS1=OFF)");
#endif
  }
  return f;
}

void log_line(double t, const char* stage, const std::string& text) {
  std::fprintf(stderr, "[controller %8.3f] %-14s %s\n", t, stage, text.c_str());
}

// The configuration file (or the demo scene's), with the command line's overrides, validated.
task::PickPlaceConfig load_config(const Options& o) {
  task::PickPlaceConfig config = o.config.empty() ? task::PickPlaceConfig{} : task::read_pick_place_config(o.config);
  if (!o.hand_eye.empty() && !o.scene_camera.empty()) throw Error("give --hand-eye or --scene-camera, not both");
  if (!o.hand_eye.empty()) {
    config.base_T_camera = calib::read_hand_eye(o.hand_eye);
    config.camera_id = calib::read_hand_eye_camera_id(o.hand_eye);
  }
  if (!o.scene_camera.empty()) {
    config.base_T_camera = task::base_T_camera_of(synth::read_scene_camera(o.scene_camera), task::demo_base_T_table());
    config.camera_id.clear();
  }
  if (!o.limb.empty()) config.limb = kin::parse_limb(o.limb);
  if (o.cycles >= 0) config.cycles = o.cycles;
  if (o.rate_hz > 0) config.rate_hz = o.rate_hz;
  if (o.grasp_timeout_s > 0) config.grasp_timeout_s = o.grasp_timeout_s;
  config.validate();
  return config;
}

// The camera whose grasps the calibration fits: --camera-id, else the hand-eye file's camera_id (--hand-eye or the
// config's hand_eye_file), else "" (the grasp input then follows the first camera id it receives).
std::string calibrated_camera_id(const Options& o, const task::PickPlaceConfig& config) {
  if (!o.camera_id.empty() && !config.camera_id.empty() && o.camera_id != config.camera_id)
    std::fprintf(stderr, "[controller] --camera-id '%s' overrides the hand-eye file's camera '%s'\n",
                 o.camera_id.c_str(), config.camera_id.c_str());
  return o.camera_id.empty() ? config.camera_id : o.camera_id;
}

class Controller {
 public:
  // Set-up: DDS, the grasp input, the arm (configured and active), the plot's storage.
  Controller(const Options& o, const task::PickPlaceConfig& config)
      : o_(o),
        config_(config),
        machine_(config),
        participant_(o.domain >= 0 ? static_cast<uint32_t>(o.domain) : dds::default_domain()),
        grasps_topic_(topics::in_namespace(o.camera, topics::kGrasps)),
        grasps_(participant_, grasps_topic_, calibrated_camera_id(o, config)),
        frames_(participant_, config.base_T_camera, frame_options(o)),
        robot_(controller::make_robot(o.joint_sink, participant_, {config.limb, o.can_config, o.robot_namespace})),
        plot_(kin::baxter_arm(config.limb, config.hand_to_tip_m)) {
    // The limb's seven joints and the gripper (the task opens and closes it): refused here, before anything
    // moves, by an arm with other joints or none.
    controller::configure_arm(*robot_, kin::baxter_arm(config.limb, config.hand_to_tip_m), /*gripper=*/true);
    robot_->activate();
    std::fprintf(stderr, "[controller] grasps from %s; joint sink: %s (%s%s%s)\n", grasps_topic_.c_str(),
                 robot_->name(), o.joint_sink.c_str(), o.robot_namespace.empty() ? "" : ", robot namespace ",
                 o.robot_namespace.c_str());
    std::fprintf(stderr, "[controller] camera: %s\n",
                 grasps_.camera_id().empty() ? "the first camera id received (no --camera-id, no id in a hand-eye file)"
                                             : ("'" + grasps_.camera_id() + "' only").c_str());
    std::fprintf(stderr, "[controller] config:\n%s\n", task::describe(config).c_str());
    if (!o.plot.empty()) plot_.reserve(static_cast<size_t>(config.rate_hz * 120));  // two minutes of periods
  }

  // The loop at the command rate until the task finishes, the arm faults, --timeout runs out or a signal
  // arrives; then the summary. Returns the exit status.
  int run() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / config_.rate_hz));
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    while (!program::stop_requested()) {
      const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (o_.timeout_s > 0 && now_s > o_.timeout_s) {
        std::fprintf(stderr, "[controller] timeout: %.1f s without finishing (stage %s)\n", o_.timeout_s,
                     task::stage_name(machine_.stage()));
        break;
      }
      if (!step(now_s) || machine_.finished()) break;
      next += period;
      std::this_thread::sleep_until(next);
    }
    finish();
    return summarize();
  }

 private:
  // One control period: read the arm and the grasps → machine.step → write. False when the arm faulted.
  bool step(double now_s) {
    grasps_.poll();
    if (grasps_.have()) frames_.use_camera_frame(grasps_.newest().header.frame_id, dds::wall_time_ns());
    if (!robot_->read(dds::wall_time_ns(), state_)) return stop_on_fault(robot_->fault());
    const int64_t wall = dds::wall_time_ns();
    const task::ControlOutputs& out = machine_.step(inputs(now_s, dds::monotonic_ns()));
    command_.send_joints = out.send_joints;
    controller::set_joints(command_.q, out.q_command);
    command_.send_gripper = out.send_gripper;
    command_.gripper_position = out.gripper_position;
    command_.gripper_force = out.gripper_force;
    command_.gripper_command_id = out.gripper_command_id;
    try {
      robot_->write(command_, wall);
    } catch (const Error& e) {
      return stop_on_fault(e.what());
    }
    log_events();
    record(now_s, out);
    announce_plan(now_s, wall);
    return true;
  }

  // Every age from a reception time on our own CLOCK_MONOTONIC (`mono`): no sender's clock is trusted for it.
  task::ControlInputs inputs(double now_s, int64_t mono) const {
    task::ControlInputs in;
    in.now_s = now_s;
    in.have_joints = state_.have_joints;
    if (state_.have_joints) in.q = controller::joint_vector(state_.q);
    in.joints_age_s = age_s(state_.joints_ns, mono);
    in.have_grasps = grasps_.have();
    in.grasps_age_s = age_s(grasps_.received_ns(), mono);
    in.grasp_frame = grasps_.arrays();
    in.grasps = &grasps_.grasps();
    in.have_gripper = state_.have_gripper;
    in.gripper_position = state_.gripper_position;
    in.gripper_moving = state_.gripper_moving;
    in.gripper_age_s = age_s(state_.gripper_ns, mono);
    return in;
  }

  // The arm stopped itself or refused the command (a CAN bus in safe stop has already quick-stopped every
  // drive): send nothing more.
  bool stop_on_fault(const std::string& why) {
    arm_fault_ = why;
    std::fprintf(stderr, "[controller] joint sink fault, stopping: %s\n", why.c_str());
    return false;
  }

  void log_events() {
    for (const auto& e : machine_.take_events()) log_line(e.t_s, task::stage_name(e.stage), e.text);
    for (const std::string& e : robot_->drain_events())
      std::fprintf(stderr, "[controller] %s: %s\n", robot_->name(), e.c_str());
  }

  void record(double now_s, const task::ControlOutputs& out) {
    if (o_.plot.empty() || !out.send_joints || !state_.have_joints) return;
    plot_.add(now_s, out.q_command, controller::joint_vector(state_.q));
    if (out.stage != plotted_stage_) plot_.mark(now_s, task::stage_name(out.stage));
    plotted_stage_ = out.stage;
  }

  void announce_plan(double now_s, int64_t wall) {
    if (machine_.plan() && !announced_plan_ && machine_.stage() == task::Stage::pregrasp) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "latency: capture → plan %.1f ms (edge pipeline %.1f ms, grasp selection + IK %.1f ms)",
                    seconds_since(grasps_.newest().header.stamp.to_ns(), wall) * 1e3, grasps_.newest().latency.total_ms,
                    machine_.stats().last_plan_ms);
      log_line(now_s, "pregrasp", buf);
      frames_.publish_target(machine_.plan()->grasp, wall);
      // Which camera's array the plan came from: with several cameras on a domain, the proof of the wiring.
      const msg::GraspArray& a = grasps_.newest();
      planned_camera_ = a.camera_id;
      planned_frame_number_ = a.frame_number;
      planned_source_frame_ = a.source_frame;
      log_line(now_s, "pregrasp",
               "planned from camera '" + a.camera_id + "' frame " + std::to_string(a.frame_number) + " ('" +
                   a.source_frame + "')");
      announced_plan_ = true;
    }
    if (machine_.stage() == task::Stage::wait_for_grasp) announced_plan_ = false;
  }

  // After the loop: the arm's last events, the arm inactive, the plot written.
  void finish() {
    for (const std::string& e : robot_->drain_events())
      std::fprintf(stderr, "[controller] %s: %s\n", robot_->name(), e.c_str());
    try {
      robot_->deactivate();
    } catch (const Error&) {
      if (arm_fault_.empty()) throw;  // after a fault the arm has already halted itself
    }
    if (!o_.plot.empty()) {
      plot_.write_png(o_.plot);
      std::fprintf(stderr, "[controller] wrote the joint-trajectory plot to %s\n", o_.plot.c_str());
    }
  }

  // The JSON summary on stdout, a line on stderr; the exit status.
  int summarize() const {
    const task::ControlStats& s = machine_.stats();
    nlohmann::json summary;
    const bool faulted = machine_.faulted() || !arm_fault_.empty();
    summary["result"] = faulted ? "fault" : machine_.stage() == task::Stage::done ? "done" : "stopped";
    if (machine_.faulted()) summary["fault"] = machine_.fault_reason();
    if (!arm_fault_.empty()) summary["fault"] = "joint sink: " + arm_fault_;
    summary["joint_sink"] = o_.joint_sink;
    summary["grasps_topic"] = grasps_topic_;
    summary["stage"] = task::stage_name(machine_.stage());
    summary["limb"] = std::string(kin::limb_name(config_.limb));
    summary["cycles"] = s.cycles_done;
    summary["grasps_refused"] = s.grasps_refused;
    summary["frames_without_grasp"] = s.frames_without_grasp;
    summary["holds"] = s.holds;
    summary["grasp_arrays"] = grasps_.arrays();
    summary["grasp_arrays_ignored"] = grasps_.ignored();  // duplicate or out of order
    summary["camera_id"] = grasps_.camera_id();
    summary["grasp_arrays_other_camera"] = grasps_.other_camera();
    nlohmann::json others = nlohmann::json::object();
    for (const auto& [id, n] : grasps_.other_cameras()) others[id] = n;
    summary["other_cameras"] = others;
    summary["mixed_grasp_topic"] = grasps_.other_camera() > 0;
    summary["grasp_arrays_other_writer"] = grasps_.other_writer();
    summary["grasp_arrays_future"] = grasps_.future();
    summary["grasp_arrays_first_of_writer"] = grasps_.first_arrays();  // possibly history: not used
    summary["joint_states_ignored"] = robot_->joint_states_ignored();
    if (const auto& p = machine_.plan()) {
      const Eigen::Vector3d t = p->grasp.translation();
      const Eigen::Quaterniond r(p->grasp.linear());
      summary["grasp_pose_base"] = {{"position_m", {t.x(), t.y(), t.z()}},
                                    {"rotation_xyzw", {r.x(), r.y(), r.z(), r.w()}},
                                    {"yaw_rad", p->yaw}};
      summary["grasp_index"] = p->index;
      summary["grasp_camera_id"] = planned_camera_;
      summary["grasp_frame_number"] = planned_frame_number_;
      summary["grasp_source_frame"] = planned_source_frame_;
      summary["grasp_error_mm"] = s.grasp_error_mm;
      summary["grasp_error_deg"] = s.grasp_error_deg;
      summary["plan_ms"] = s.last_plan_ms;
      summary["cycle_s"] = s.last_cycle_s;
    }
    std::printf("%s\n", summary.dump().c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "[controller] %s: %d cycle(s), %d grasp(s) refused, %d hold(s)\n",
                 summary["result"].get<std::string>().c_str(), s.cycles_done, s.grasps_refused, s.holds);
    if (grasps_.other_camera() > 0)
      std::fprintf(stderr, "[controller] mixed grasp topic %s: %llu array(s) of other cameras %s, unused\n",
                   grasps_topic_.c_str(), static_cast<unsigned long long>(grasps_.other_camera()),
                   others.dump().c_str());
    if (faulted) return 3;
    if (machine_.stage() == task::Stage::done) return 0;
    if (program::stop_requested()) return 0;  // stopped by a signal: not a failure
    return 2;                                 // --timeout ran out
  }

  const Options& o_;
  const task::PickPlaceConfig config_;
  task::PickPlaceMachine machine_;
  const dds::Participant participant_;
  const std::string grasps_topic_;
  controller::GraspInput grasps_;
  controller::FramePublisher frames_;
  std::unique_ptr<robot::RobotInterface> robot_;  // after the participant: a DDS arm's endpoints belong to it
  controller::TrajectoryPlot plot_;
  robot::ArmState state_;
  robot::ArmCommand command_;
  std::string arm_fault_;  // why the arm stopped or refused a command; the run ends with a fault
  task::Stage plotted_stage_ = task::Stage::waiting;
  bool announced_plan_ = false;
  std::string planned_camera_, planned_source_frame_;  // the array behind the newest plan
  uint64_t planned_frame_number_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grconv-controller: pick-and-place on Baxter from GR-ConvNet grasps over DDS"};
  Options o;
  app.add_option("--config", o.config, "Controller configuration JSON (docs/controller.md); default: the demo scene");
  app.add_option("--hand-eye", o.hand_eye, "Camera pose from `grconv calibrate hand-eye` (overrides the config)");
  app.add_option("--scene-camera", o.scene_camera,
                 "A synthetic scene's camera.json, placed on the demo table (overrides the config)");
  app.add_option("--limb", o.limb, "left or right (overrides the config)");
  app.add_option("--cycles", o.cycles, "Pick-and-place cycles before exiting; 0 = run until stopped")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rate", o.rate_hz, "Command rate in Hz (overrides the config)")->check(CLI::PositiveNumber);
  app.add_option("--grasp-timeout", o.grasp_timeout_s,
                 "Watchdog: hold when the newest grasps are older than this (s; overrides the config, default 0.5)")
      ->check(CLI::PositiveNumber);
  app.add_option("--timeout", o.timeout_s, "Give up (exit 2) after this many seconds")->check(CLI::NonNegativeNumber);
  app.add_option("--plot", o.plot, "Write the joint-trajectory plot (commanded and measured, stages marked) as PNG");
  app.add_option(
      "--joint-sink", o.joint_sink,
      "Where joint set-points go: dds (default, Baxter JointCommand), ros1 (a real Baxter through its SDK's ROS 1 "
      "topics; master from $ROS_MASTER_URI), can:IFACE (CiA 402 drives on "
      "SocketCAN, e.g. can:can0), can:sim (simulated drives in a child process), can:unix:ADDR");
  app.add_option(
      "--can-config", o.can_config,
      "CAN bus configuration: joint → node id, counts per radian (default drivers/can/config/baxter_<limb>.yaml)");
  app.add_option("--camera", o.camera,
                 "Follow the grasps of the edge node started with --namespace NS: rt/NS/grconv/grasps (default: "
                 "rt/grconv/grasps)");
  app.add_option("--camera-id", o.camera_id,
                 "Use only grasp arrays with this camera_id (the edge node's --camera-id; default: the hand-eye file's "
                 "camera_id, else the first camera id received)");
  app.add_option("--robot-namespace", o.robot_namespace,
                 "The DDS arm's topics under rt/NS/robot/... (grconv-sim-baxter --namespace NS), so several arms share "
                 "one domain");
  app.add_option("--base-frame", o.frames.base_frame,
                 "The robot's base TF frame (rt/tf_static's parent, the target's frame)")
      ->capture_default_str();
  app.add_option("--camera-frame", o.frames.camera_frame,
                 "The camera's optical TF frame until a grasp array names one (rt/tf_static's child)")
      ->capture_default_str();
  app.add_flag("--ros1-publish", o.ros1_publish,
               "Also publish /tf_static (latched) and the selected grasp over ROS 1 (master from $ROS_MASTER_URI)");
  app.add_option("--domain", o.domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  program::stop_on_signals();
  try {
    Controller controller(o, load_config(o));
    const int status = controller.run();
#if GRCONV_ROS1_VISUALS
    g_ros1_frames.reset();
#endif
    return status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-controller: error: %s\n", e.what());
    return 1;
  }
}
