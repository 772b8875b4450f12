// grconv-controller: grasps (rt/grconv/grasps) + joint states (rt/robot/joint_states) → hand-eye → IK →
// pick-and-place → JointCommand (position mode) and gripper commands at a fixed rate. The task logic is
// calib/task/pick_place.hpp; this file is the DDS plumbing, the clock and the logs.
// --joint-sink can:WHERE sends the joint (and gripper) set-points to CiA 402 drives over CAN instead
// (drivers/can/can_joint_sink.hpp); the arm's measured positions then come from the drives, not from DDS.
#include <CLI/CLI.hpp>

#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "calib/calib_file.hpp"
#include "calib/kinematics/baxter.hpp"
#include "calib/task/demo_scene.hpp"
#include "calib/task/pick_place.hpp"
#include "drivers/can/can_joint_sink.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/sample_order.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/robot/dds_joint_sink.hpp"
#include "drivers/robot/limb_joints.hpp"
#include "grconv-controller/trajectory_plot.hpp"
#include "model/core/error.hpp"
#include "model/synth/scene_camera.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using namespace grconv;

struct Options {
  std::string config, hand_eye, scene_camera, limb, plot;
  std::string joint_sink = "dds", can_config;
  int cycles = -1;
  double rate_hz = 0, timeout_s = 0, grasp_timeout_s = 0;
  int domain = -1;
};

double seconds_since(int64_t wall_ns, int64_t now_ns) { return static_cast<double>(now_ns - wall_ns) * 1e-9; }

void log_line(double t, const char* stage, const std::string& text) {
  std::fprintf(stderr, "[controller %8.3f] %-14s %s\n", t, stage, text.c_str());
}

int run(const Options& o) {
  task::PickPlaceConfig config = o.config.empty() ? task::PickPlaceConfig{} : task::read_pick_place_config(o.config);
  if (!o.hand_eye.empty() && !o.scene_camera.empty()) throw Error("give --hand-eye or --scene-camera, not both");
  if (!o.hand_eye.empty()) config.base_T_camera = calib::read_hand_eye(o.hand_eye);
  if (!o.scene_camera.empty())
    config.base_T_camera = task::base_T_camera_of(synth::read_scene_camera(o.scene_camera), task::demo_base_T_table());
  if (!o.limb.empty()) config.limb = kin::parse_limb(o.limb);
  if (o.cycles >= 0) config.cycles = o.cycles;
  if (o.rate_hz > 0) config.rate_hz = o.rate_hz;
  if (o.grasp_timeout_s > 0) config.grasp_timeout_s = o.grasp_timeout_s;
  config.validate();

  task::PickPlaceMachine machine(config);
  const std::string limb(kin::limb_name(config.limb));
  const dds::Participant participant(o.domain >= 0 ? static_cast<uint32_t>(o.domain) : dds::default_domain());
  dds::Reader<msg::GraspArray> grasp_reader(participant, topics::kGrasps, topics::kGraspsQos);
  dds::Reader<msg::JointState> joint_reader(participant, topics::kJointStates, topics::kStateQos);
  const bool left = config.limb == kin::Limb::left;
  dds::Reader<msg::GripperState> gripper_reader(
      participant, left ? topics::kLeftGripperState : topics::kRightGripperState, topics::kStateQos);
  dds::Writer<msg::GripperCommand> gripper_writer(
      participant, left ? topics::kLeftGripperCommand : topics::kRightGripperCommand, topics::kCommandQos);
  // The joint command sink: DDS (Baxter's JointCommand) by default, or CiA 402 drives on a CAN bus.
  std::unique_ptr<robot::JointCommandSink> sink_owner;
  can::CanJointSink* can_sink = nullptr;
  if (o.joint_sink == "dds") {
    sink_owner = std::make_unique<robot::DdsJointCommandSink>(
        participant, left ? topics::kLeftJointCommand : topics::kRightJointCommand);
  } else if (o.joint_sink.rfind("can:", 0) == 0) {
    auto c = can::make_can_joint_sink(o.joint_sink.substr(4), o.can_config, limb);
    can_sink = c.get();
    sink_owner = std::move(c);
  } else {
    throw Error("--joint-sink '" + o.joint_sink + "': expected dds, can:IFACE, can:sim or can:unix:ADDR");
  }
  robot::JointCommandSink& sink = *sink_owner;
  const bool can_gripper = can_sink && can_sink->has_gripper();
  robot::LimbJoints limb_joints(config.limb);
  sink.configure(limb_joints.names());
  sink.activate();
  std::fprintf(stderr, "[controller] joint sink: %s (%s)\n", sink.name(), o.joint_sink.c_str());
  std::string sink_fault;  // set when the sink refuses a write (CAN safe stop): the arm is halted, we stop
  std::array<double, kin::kArmDof> can_q{};
  double can_gripper_command = 100;

  std::fprintf(stderr, "[controller] config:\n%s\n", task::describe(config).c_str());

  msg::GraspArray grasps_msg, grasps_in;
  msg::JointState joints_in;
  msg::GripperState gripper_in, gripper_state_in;  // the last valid state; the one being taken
  dds::SampleInfo info;
  std::vector<task::CameraGrasp> grasps;
  grasps.reserve(64);
  bool have_grasps = false, have_joints = false, have_gripper = false;
  int64_t grasps_ns = 0, joints_ns = 0, gripper_ns = 0;
  uint64_t grasp_arrays = 0;
  dds::NewerOnly grasp_order, joint_order;  // duplicates and samples older than the newest used are ignored
  kin::JointVector q = kin::JointVector::Zero();
  std::string why, last_why;
  // Samples from other processes are checked field by field before use (drivers/dds/received.hpp); each
  // new reason for a refusal is logged once.
  const auto refused = [&](const char* what) {
    if (why != last_why) std::fprintf(stderr, "[controller] ignoring %s: %s\n", what, why.c_str());
    last_why = why;
  };
  msg::GripperCommand gripper_cmd;
  gripper_cmd.gripper = limb + "_gripper";

  // The plot records each control period (storage reserved up front: two minutes at the command rate).
  controller::TrajectoryPlot plot(kin::baxter_arm(config.limb, config.hand_to_tip_m));
  if (!o.plot.empty()) plot.reserve(static_cast<size_t>(config.rate_hz * 120));
  task::Stage plotted_stage = task::Stage::waiting;

  const auto period = std::chrono::duration<double>(1.0 / config.rate_hz);
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  bool announced_plan = false;
  while (!g_stop) {
    const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.timeout_s > 0 && now_s > o.timeout_s) {
      std::fprintf(stderr, "[controller] timeout: %.1f s without finishing (stage %s)\n", o.timeout_s,
                   task::stage_name(machine.stage()));
      break;
    }
    // Newest of each (keep-last 1 queues; drain in case more arrived).
    while (grasp_reader.try_take(grasps_in, &info)) {
      if (!msg::valid(grasps_in, &why)) {
        refused("grasp array");
        continue;
      }
      if (!grasp_order.take(grasps_in.header.stamp.to_ns())) continue;
      std::swap(grasps_msg, grasps_in);
      grasps_ns = info.source_timestamp_ns;
      have_grasps = true;
      ++grasp_arrays;
      grasps.clear();
      for (const msg::Grasp& g : grasps_msg.grasps) {
        task::CameraGrasp c;
        c.u = g.u;
        c.v = g.v;
        c.angle = g.angle;
        c.quality = g.quality;
        c.p_camera = Eigen::Vector3d(g.x, g.y, g.z);
        c.depth_valid = g.depth_valid;
        grasps.push_back(c);
      }
    }
    while (joint_reader.try_take(joints_in, &info)) {
      if (!msg::valid(joints_in, &why)) {
        refused("joint state");
        continue;
      }
      if (!joint_order.newer(joints_in.header.stamp.to_ns())) {
        joint_order.count_ignored();
        continue;
      }
      if (limb_joints.extract(joints_in, q, &why)) {
        joint_order.accept(joints_in.header.stamp.to_ns());
        joints_ns = info.source_timestamp_ns;
        have_joints = true;
      } else {
        refused("joint state");
      }
    }
    while (gripper_reader.try_take(gripper_state_in, &info)) {
      if (!msg::valid(gripper_state_in, &why)) {
        refused("gripper state");
        continue;
      }
      std::swap(gripper_in, gripper_state_in);
      gripper_ns = info.source_timestamp_ns;
      have_gripper = true;
    }
    if (can_sink && can_sink->read_positions(can_q)) {  // on CAN the drives report the arm (TPDO each SYNC)
      for (size_t j = 0; j < kin::kArmDof; ++j) q[static_cast<Eigen::Index>(j)] = can_q[j];
      joints_ns = dds::wall_time_ns();
      have_joints = true;
    }
    if (can_gripper) {
      gripper_in.position = can_sink->read_gripper();
      gripper_in.moving = std::abs(gripper_in.position - can_gripper_command) > 1.0;
      gripper_ns = dds::wall_time_ns();
      have_gripper = true;
    }
    const int64_t wall = dds::wall_time_ns();
    task::ControlInputs in;
    in.now_s = now_s;
    in.have_joints = have_joints;
    in.q = q;
    in.joints_age_s = seconds_since(joints_ns, wall);
    in.have_grasps = have_grasps;
    in.grasps_age_s = seconds_since(grasps_ns, wall);
    in.grasp_frame = grasp_arrays;
    in.grasps = &grasps;
    in.have_gripper = have_gripper;
    in.gripper_position = gripper_in.position;
    in.gripper_moving = gripper_in.moving;
    in.gripper_age_s = seconds_since(gripper_ns, wall);
    const task::ControlOutputs& out = machine.step(in);
    try {
      if (out.send_joints) sink.write({out.q_command.data(), kin::kArmDof}, wall);
      if (out.send_gripper && can_gripper) {
        can_sink->write_gripper(out.gripper_position);
        can_gripper_command = out.gripper_position;
      }
    } catch (const Error& e) {
      // A CAN sink in safe stop has already quick-stopped every drive: send nothing more and stop here.
      sink_fault = e.what();
      std::fprintf(stderr, "[controller] joint sink refused the command, stopping: %s\n", e.what());
      break;
    }
    if (out.send_gripper && !can_gripper) {
      gripper_cmd.header.stamp = msg::Time::from_ns(wall);
      gripper_cmd.command = msg::GripperCommand::go;
      gripper_cmd.position = out.gripper_position;
      gripper_cmd.force = out.gripper_force;
      gripper_cmd.command_id = out.gripper_command_id;
      gripper_writer.write(gripper_cmd, wall);
    }
    for (const auto& e : machine.take_events()) log_line(e.t_s, task::stage_name(e.stage), e.text);
    if (!o.plot.empty() && out.send_joints && have_joints) {
      plot.add(now_s, out.q_command, q);
      if (out.stage != plotted_stage) plot.mark(now_s, task::stage_name(out.stage));
      plotted_stage = out.stage;
    }
    if (machine.plan() && !announced_plan && machine.stage() == task::Stage::pregrasp) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "latency: capture → plan %.1f ms (edge pipeline %.1f ms, grasp selection + IK %.1f ms)",
                    seconds_since(grasps_msg.header.stamp.to_ns(), wall) * 1e3, grasps_msg.latency.total_ms,
                    machine.stats().last_plan_ms);
      log_line(now_s, "pregrasp", buf);
      announced_plan = true;
    }
    if (machine.stage() == task::Stage::wait_for_grasp) announced_plan = false;
    if (machine.finished()) break;
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  if (can_sink)
    for (const std::string& e : can_sink->master().drain_events()) std::fprintf(stderr, "[controller] can: %s\n", e.c_str());
  try {
    sink.deactivate();
  } catch (const Error& e) {
    if (sink_fault.empty()) throw;  // after a safe stop the drives are already halted
  }
  if (!o.plot.empty()) {
    plot.write_png(o.plot);
    std::fprintf(stderr, "[controller] wrote the joint-trajectory plot to %s\n", o.plot.c_str());
  }

  const task::ControlStats& s = machine.stats();
  nlohmann::json summary;
  const bool faulted = machine.faulted() || !sink_fault.empty();
  summary["result"] = faulted ? "fault" : machine.stage() == task::Stage::done ? "done" : "stopped";
  if (machine.faulted()) summary["fault"] = machine.fault_reason();
  if (!sink_fault.empty()) summary["fault"] = "joint sink: " + sink_fault;
  summary["joint_sink"] = o.joint_sink;
  summary["stage"] = task::stage_name(machine.stage());
  summary["limb"] = limb;
  summary["cycles"] = s.cycles_done;
  summary["grasps_refused"] = s.grasps_refused;
  summary["frames_without_grasp"] = s.frames_without_grasp;
  summary["holds"] = s.holds;
  summary["grasp_arrays"] = grasp_arrays;
  summary["grasp_arrays_ignored"] = grasp_order.ignored();  // duplicate or out of order
  summary["joint_states_ignored"] = joint_order.ignored();
  if (const auto& p = machine.plan()) {
    const Eigen::Vector3d t = p->grasp.translation();
    const Eigen::Quaterniond r(p->grasp.linear());
    summary["grasp_pose_base"] = {{"position_m", {t.x(), t.y(), t.z()}},
                                  {"rotation_xyzw", {r.x(), r.y(), r.z(), r.w()}},
                                  {"yaw_rad", p->yaw}};
    summary["grasp_index"] = p->index;
    summary["grasp_error_mm"] = s.grasp_error_mm;
    summary["grasp_error_deg"] = s.grasp_error_deg;
    summary["plan_ms"] = s.last_plan_ms;
    summary["cycle_s"] = s.last_cycle_s;
  }
  std::printf("%s\n", summary.dump().c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "[controller] %s: %d cycle(s), %d grasp(s) refused, %d hold(s)\n",
               summary["result"].get<std::string>().c_str(), s.cycles_done, s.grasps_refused, s.holds);
  if (faulted) return 3;
  if (machine.stage() == task::Stage::done || g_stop) return 0;  // finished, or stopped by a signal
  return 2;                                                       // --timeout ran out
}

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
  app.add_option("--joint-sink", o.joint_sink,
                 "Where joint set-points go: dds (default, Baxter JointCommand), can:IFACE (CiA 402 drives on "
                 "SocketCAN, e.g. can:can0), can:sim (simulated drives in a child process), can:unix:ADDR");
  app.add_option("--can-config", o.can_config,
                 "CAN bus configuration: joint → node id, counts per radian (default drivers/can/config/baxter_<limb>.yaml)");
  app.add_option("--domain", o.domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")->check(CLI::Range(0, 232));
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-controller: error: %s\n", e.what());
    return 1;
  }
}
