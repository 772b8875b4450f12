// grconv-sim-baxter --ros1: the simulated Baxter on the SDK's ROS 1 topics. The loop is the DDS one's: take
// the newest commands, step the same joint dynamics and grippers, publish the state, record it.
#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "calib/kinematics/forward.hpp"
#include "calib/kinematics/joint_dynamics.hpp"
#include "common/stop_signal.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/ros1/sim_baxter_node.hpp"
#include "grconv-sim-baxter/sim_options.hpp"
#include "model/base/error.hpp"

namespace grconv::sim {
namespace {

volatile std::sig_atomic_t g_estop = 0, g_toggle_joint_states = 0;
void on_estop(int) { g_estop = 1; }
void on_toggle(int) { g_toggle_joint_states = 1; }

struct Limb {
  kin::Limb limb;
  kin::ArmModel arm;
  kin::FirstOrderJoints joints;
  kin::SimulatedGripper gripper;
  Limb(kin::Limb l, const Options& o)
      : limb(l),
        arm(kin::baxter_arm(l, o.hand_to_tip_m)),
        joints(arm, o.tau_s, kin::baxter_neutral()),
        gripper(o.gripper_rate, 100.0) {}
};

std::vector<double> vec(const kin::JointVector& v) { return {v.data(), v.data() + kin::kArmDof}; }

}  // namespace

int run_ros1(const Options& o) {
  std::signal(SIGUSR1, on_estop);
  std::signal(SIGUSR2, on_toggle);
  ros1::SimBaxterNode node(o.gripper_id, o.gripper_id, /*start_calibrated=*/false, o.enable_delay_s);
  std::array<Limb, 2> limbs{Limb(kin::Limb::left, o), Limb(kin::Limb::right, o)};
  std::ofstream record;
  if (!o.record.empty()) {
    record.open(o.record);
    if (!record) throw Error(o.record + ": cannot write");
  }
  std::fprintf(stderr,
               "[sim-baxter] ROS 1 at %.0f Hz, joint time constant %.3f s, gripper %.0f %%/s, gripper id %u, enabling "
               "takes %.2f s\n",
               o.rate_hz, o.tau_s, o.gripper_rate, o.gripper_id, o.enable_delay_s);
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto start = std::chrono::steady_clock::now();
  auto next = start, last = start;
  bool joints_paused = false;
  std::array<ros1::SimLimbState, 2> state;
  ros1::SimJointCommand joint_in;
  ros1::SimGripperCommand gripper_in;
  std::array<std::vector<kin::JointVector>, 2> applied;  // each limb's joint commands this tick, for the record
  while (!program::stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    const double t = std::chrono::duration<double>(now - start).count();
    if (o.duration_s > 0 && t >= o.duration_s) break;
    if (g_estop) {
      g_estop = 0;
      node.press_estop();
    }
    if (g_toggle_joint_states) {
      g_toggle_joint_states = 0;
      joints_paused = !joints_paused;
      node.pause_joint_states(joints_paused);
    }
    const double step = std::chrono::duration<double>(now - last).count();
    last = now;
    for (size_t k = 0; k < 2; ++k) {
      Limb& l = limbs[k];
      node.take(l.limb, joint_in, gripper_in);
      node.take_commands(l.limb, applied[k]);
      if (joint_in.have) {
        kin::JointVector target = l.joints.target();
        for (int i = 0; i < kin::kArmDof; ++i)
          if (joint_in.named[static_cast<size_t>(i)]) target[i] = joint_in.target[i];
        l.joints.set_target(target);  // clamped to the joint limits
      }
      if (gripper_in.kind == ros1::SimGripperCommand::go) l.gripper.command(gripper_in.position);
      if (gripper_in.kind == ros1::SimGripperCommand::stop) l.gripper.command(l.gripper.position());
      // The real robot holds still when e-stopped: the brakes engage where the arm is.
      if (!node.enabled()) l.joints.set_target(l.joints.position());
      l.joints.step(step);
      l.gripper.step(step);
      state[k].q = l.joints.position();
      state[k].qd = l.joints.velocity();
      state[k].gripper_position = l.gripper.position();
      state[k].gripper_moving = l.gripper.moving();
    }
    const int64_t wall = clock::wall_ns();
    node.publish(state, wall);
    for (const std::string& e : node.drain_events()) std::fprintf(stderr, "[sim-baxter %7.2f] %s\n", t, e.c_str());
    if (record.is_open()) {
      nlohmann::json line;
      line["t"] = t;
      line["wall_ns"] = wall;
      line["enabled"] = node.enabled();
      for (const Limb& l : limbs) {
        const Eigen::Isometry3d tcp = kin::forward_kinematics(l.arm, l.joints.position());
        const Eigen::Quaterniond r(tcp.linear());
        line[std::string(kin::limb_name(l.limb))] = {
            {"q", vec(l.joints.position())},
            {"qd", vec(l.joints.velocity())},
            {"target", vec(l.joints.target())},
            {"tcp", {tcp.translation().x(), tcp.translation().y(), tcp.translation().z(), r.x(), r.y(), r.z(), r.w()}},
            {"gripper", l.gripper.position()},
            {"gripper_target", l.gripper.target()}};
        // The joint commands applied since the last line, each in full: what the robot was told.
        nlohmann::json commands = nlohmann::json::array();
        for (const kin::JointVector& c : applied[l.limb == kin::Limb::left ? 0 : 1]) commands.push_back(vec(c));
        line[std::string(kin::limb_name(l.limb))]["commands"] = commands;
      }
      record << line.dump() << "\n";
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  record.flush();
  const ros1::SimCounters c = node.counters();
  std::fprintf(stderr,
               "[sim-baxter] stopped: %llu joint commands applied, %llu ignored while disabled or e-stopped, %llu "
               "rejected, %llu gripper commands with a wrong id\n",
               static_cast<unsigned long long>(c.joint_commands),
               static_cast<unsigned long long>(c.ignored_while_disabled), static_cast<unsigned long long>(c.rejected),
               static_cast<unsigned long long>(c.gripper_wrong_id));
  return 0;
}

}  // namespace grconv::sim
