#include "drivers/ros1/sim_baxter_node.hpp"

#include <baxter_core_msgs/AssemblyState.h>
#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/EndEffectorState.h>
#include <baxter_core_msgs/JointCommand.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>

#include "drivers/ros1/baxter_topics.hpp"
#include "model/base/error.hpp"

namespace grconv::ros1 {
namespace {

constexpr const char* kShort[kin::kArmDof] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};

ros::Time to_ros(int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

}  // namespace

struct SimBaxterNode::Impl {
  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> node;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Publisher joints_pub, state_pub;
  std::array<ros::Publisher, 2> gripper_pubs;
  std::vector<ros::Subscriber> subs;

  // The published joint state: the robot's 17 joints, alphabetical, and where each limb's joints sit in it.
  sensor_msgs::JointState joints_msg;
  std::array<std::array<size_t, kin::kArmDof>, 2> slot{};
  std::array<baxter_core_msgs::EndEffectorState, 2> gripper_msgs;
  baxter_core_msgs::AssemblyState state_msg;

  mutable std::mutex mutex;  // between roscpp's spinner thread and the simulator's loop
  bool enabled = false, stopped = false, joints_paused = false;
  double enable_delay_s = 0;
  bool enable_requested = false;  // while the enabling takes enable_delay_s
  std::chrono::steady_clock::time_point enable_requested_at;
  std::array<std::vector<kin::JointVector>, 2> applied;  // joint commands since take_commands()
  std::array<uint32_t, 2> gripper_id{};
  std::array<bool, 2> calibrated{};
  std::array<SimJointCommand, 2> joint_in;
  std::array<SimGripperCommand, 2> gripper_in;
  SimCounters counters;
  std::vector<std::string> events;
  std::string last_rejection;

  void reject(const std::string& why) {
    ++counters.rejected;
    if (why != last_rejection) events.push_back("rejected joint command: " + why);
    last_rejection = why;
  }

  void on_enable(const std_msgs::Bool& b) {
    std::lock_guard lock(mutex);
    if (stopped) {
      events.push_back("enable refused: the e-stop is asserted");
      return;
    }
    if (b.data && !enabled && enable_delay_s > 0) {
      if (!enable_requested) {
        enable_requested = true;
        enable_requested_at = std::chrono::steady_clock::now();
        char line[64];
        std::snprintf(line, sizeof line, "enable requested: enabled in %.2f s", enable_delay_s);
        events.emplace_back(line);
      }
      return;
    }
    if (b.data != enabled) events.push_back(b.data ? "enabled" : "disabled");
    enabled = b.data;
    enable_requested = false;
  }
  // Callers hold `mutex`.
  void finish_enabling() {
    if (!enable_requested || stopped ||
        std::chrono::steady_clock::now() - enable_requested_at < std::chrono::duration<double>(enable_delay_s))
      return;
    enable_requested = false;
    enabled = true;
    events.push_back("enabled");
  }

  void on_joint_command(size_t k, const baxter_core_msgs::JointCommand& c) {
    std::lock_guard lock(mutex);
    if (!enabled || stopped) {
      ++counters.ignored_while_disabled;
      return;
    }
    if (c.mode != baxter_core_msgs::JointCommand::POSITION_MODE)
      return reject("mode " + std::to_string(c.mode) + " (only position mode is simulated)");
    if (c.names.size() != c.command.size()) return reject("names and commands differ in length");
    SimJointCommand next = joint_in[k];
    const std::string prefix = k == 0 ? "left_" : "right_";
    for (size_t n = 0; n < c.names.size(); ++n) {
      size_t i = 0;
      while (i < kin::kArmDof && c.names[n] != prefix + kShort[i]) ++i;
      if (i == kin::kArmDof) return reject("unknown joint '" + c.names[n] + "'");
      if (!std::isfinite(c.command[n])) return reject("non-finite command for " + c.names[n]);
      next.target[static_cast<Eigen::Index>(i)] = c.command[n];
      next.named[i] = true;
    }
    next.have = true;
    joint_in[k] = next;
    applied[k].push_back(next.target);
    ++counters.joint_commands;
  }

  void on_gripper_command(size_t k, const baxter_core_msgs::EndEffectorCommand& c) {
    using C = baxter_core_msgs::EndEffectorCommand;
    std::lock_guard lock(mutex);
    if (c.id != gripper_id[k]) {
      ++counters.gripper_wrong_id;
      events.push_back("ignored a gripper command with id " + std::to_string(c.id) + " (this gripper is " +
                       std::to_string(gripper_id[k]) + ")");
      return;
    }
    if (!enabled || stopped) return;
    if (c.command == C::CMD_CALIBRATE) {
      gripper_in[k].kind = SimGripperCommand::calibrate;
      calibrated[k] = true;
    } else if (c.command == C::CMD_STOP) {
      gripper_in[k].kind = SimGripperCommand::stop;
    } else if (c.command == C::CMD_GO) {
      const nlohmann::json args = nlohmann::json::parse(c.args, nullptr, false);
      if (!args.is_object() || !args.contains("position") || !args["position"].is_number()) {
        events.push_back("ignored go with args '" + c.args + "' (want {\"position\": P})");
        return;
      }
      if (!calibrated[k]) {
        events.push_back("ignored go: the gripper is not calibrated");
        return;
      }
      gripper_in[k].kind = SimGripperCommand::go;
      gripper_in[k].position = std::clamp(args["position"].get<double>(), 0.0, 100.0);
    }
  }
};

SimBaxterNode::SimBaxterNode(uint32_t left_gripper_id, uint32_t right_gripper_id, bool start_calibrated,
                             double enable_delay_s)
    : impl_(std::make_unique<Impl>()) {
  init_node("grconv_sim_baxter");
  Impl& m = *impl_;
  m.enable_delay_s = enable_delay_s;
  if (!ros::master::check()) throw Error("no ROS master answers at " + ros::master::getURI());
  m.gripper_id = {left_gripper_id, right_gripper_id};
  m.calibrated = {start_calibrated, start_calibrated};
  std::vector<std::string> names = {"head_nod", "head_pan", "torso_t0"};
  for (const char* limb : {"left_", "right_"})
    for (const char* s : kShort) names.push_back(std::string(limb) + s);
  std::sort(names.begin(), names.end());
  m.joints_msg.name = names;
  m.joints_msg.position.assign(names.size(), 0.0);
  m.joints_msg.velocity.assign(names.size(), 0.0);
  m.joints_msg.effort.assign(names.size(), 0.0);
  for (size_t k = 0; k < 2; ++k)
    for (size_t i = 0; i < kin::kArmDof; ++i)
      m.slot[k][i] = static_cast<size_t>(
          std::find(names.begin(), names.end(), std::string(k == 0 ? "left_" : "right_") + kShort[i]) - names.begin());

  m.node = std::make_unique<ros::NodeHandle>();
  m.node->setCallbackQueue(&m.queue);
  m.joints_pub = m.node->advertise<sensor_msgs::JointState>(kJointStates, 4);
  m.state_pub = m.node->advertise<baxter_core_msgs::AssemblyState>(kRobotState, 4, /*latch=*/true);
  const ros::TransportHints no_delay = ros::TransportHints().tcpNoDelay();
  m.subs.push_back(m.node->subscribe(kSuperEnable, 4, &Impl::on_enable, &m, no_delay));
  for (size_t k = 0; k < 2; ++k) {
    const kin::Limb limb = k == 0 ? kin::Limb::left : kin::Limb::right;
    m.gripper_pubs[k] = m.node->advertise<baxter_core_msgs::EndEffectorState>(gripper_state_topic(limb), 4);
    m.subs.push_back(m.node->subscribe<baxter_core_msgs::JointCommand>(
        joint_command_topic(limb), 4,
        [&m, k](const baxter_core_msgs::JointCommand::ConstPtr& c) { m.on_joint_command(k, *c); }, ros::VoidConstPtr(),
        no_delay));
    m.subs.push_back(m.node->subscribe<baxter_core_msgs::EndEffectorCommand>(
        gripper_command_topic(limb), 4,
        [&m, k](const baxter_core_msgs::EndEffectorCommand::ConstPtr& c) { m.on_gripper_command(k, *c); },
        ros::VoidConstPtr(), no_delay));
  }
  m.spinner = std::make_unique<ros::AsyncSpinner>(1, &m.queue);
  m.spinner->start();
}

SimBaxterNode::~SimBaxterNode() {
  impl_->spinner->stop();
  for (auto& s : impl_->subs) s.shutdown();
}

void SimBaxterNode::take(kin::Limb limb, SimJointCommand& joints, SimGripperCommand& gripper) {
  const size_t k = limb == kin::Limb::left ? 0 : 1;
  std::lock_guard lock(impl_->mutex);
  joints = impl_->joint_in[k];
  impl_->joint_in[k].have = false;
  gripper = impl_->gripper_in[k];
  impl_->gripper_in[k].kind = SimGripperCommand::none;
}

void SimBaxterNode::take_commands(kin::Limb limb, std::vector<kin::JointVector>& commands) {
  std::lock_guard lock(impl_->mutex);
  commands.swap(impl_->applied[limb == kin::Limb::left ? 0 : 1]);
  impl_->applied[limb == kin::Limb::left ? 0 : 1].clear();
}

void SimBaxterNode::publish(const std::array<SimLimbState, 2>& limbs, int64_t wall_ns) {
  using E = baxter_core_msgs::EndEffectorState;
  Impl& m = *impl_;
  bool paused, enabled, stopped;
  std::array<bool, 2> calibrated;
  std::array<uint32_t, 2> ids;
  {
    std::lock_guard lock(m.mutex);
    m.finish_enabling();
    paused = m.joints_paused;
    enabled = m.enabled;
    stopped = m.stopped;
    calibrated = m.calibrated;
    ids = m.gripper_id;
  }
  const ros::Time stamp = to_ros(wall_ns);
  if (!paused) {
    m.joints_msg.header.stamp = stamp;
    ++m.joints_msg.header.seq;
    for (size_t k = 0; k < 2; ++k)
      for (size_t i = 0; i < kin::kArmDof; ++i) {
        m.joints_msg.position[m.slot[k][i]] = limbs[k].q[static_cast<Eigen::Index>(i)];
        m.joints_msg.velocity[m.slot[k][i]] = limbs[k].qd[static_cast<Eigen::Index>(i)];
      }
    m.joints_pub.publish(m.joints_msg);
  }
  for (size_t k = 0; k < 2; ++k) {
    E& g = m.gripper_msgs[k];
    g.timestamp = stamp;
    g.id = ids[k];
    g.enabled = enabled ? E::STATE_TRUE : E::STATE_FALSE;
    g.calibrated = calibrated[k] ? E::STATE_TRUE : E::STATE_FALSE;
    g.ready = enabled && calibrated[k] ? E::STATE_TRUE : E::STATE_FALSE;
    g.moving = limbs[k].gripper_moving ? E::STATE_TRUE : E::STATE_FALSE;
    g.gripping = E::STATE_FALSE;  // no objects are simulated
    g.missed = !limbs[k].gripper_moving && limbs[k].gripper_position <= 0.0 ? E::STATE_TRUE : E::STATE_FALSE;
    g.error = E::STATE_FALSE;
    g.reverse = E::STATE_FALSE;
    g.position = static_cast<float>(limbs[k].gripper_position);
    g.force = 0;
    m.gripper_pubs[k].publish(g);
  }
  using A = baxter_core_msgs::AssemblyState;
  m.state_msg.enabled = enabled;
  m.state_msg.ready = enabled && !stopped;
  m.state_msg.stopped = stopped;
  m.state_msg.error = false;
  m.state_msg.estop_button = stopped ? A::ESTOP_BUTTON_PRESSED : A::ESTOP_BUTTON_UNPRESSED;
  m.state_msg.estop_source = stopped ? A::ESTOP_SOURCE_USER : A::ESTOP_SOURCE_NONE;
  m.state_pub.publish(m.state_msg);
}

void SimBaxterNode::press_estop() {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->stopped) impl_->events.push_back("e-stop pressed: disabled, commands ignored from now on");
  impl_->stopped = true;
  impl_->enabled = false;
}

void SimBaxterNode::pause_joint_states(bool paused) {
  std::lock_guard lock(impl_->mutex);
  if (paused != impl_->joints_paused) impl_->events.push_back(paused ? "joint states paused" : "joint states resumed");
  impl_->joints_paused = paused;
}

bool SimBaxterNode::enabled() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->enabled;
}

SimCounters SimBaxterNode::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

std::vector<std::string> SimBaxterNode::drain_events() {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::string> out;
  out.swap(impl_->events);
  return out;
}

}  // namespace grconv::ros1
