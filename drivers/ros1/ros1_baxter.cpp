#include "drivers/ros1/ros1_baxter.hpp"

#include <baxter_core_msgs/AssemblyState.h>
#include <baxter_core_msgs/EndEffectorCommand.h>
#include <baxter_core_msgs/EndEffectorState.h>
#include <baxter_core_msgs/JointCommand.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <boost/make_shared.hpp>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>

#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "calib/kinematics/baxter.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/ros1/baxter_topics.hpp"
#include "drivers/ros1/master_probe.hpp"
#include "model/base/error.hpp"

namespace ros::master {
// roscpp's own (exported, not in its headers): where the master is, from "__master" or ROS_MASTER_URI.
void init(const M_string& remappings);
}  // namespace ros::master

namespace grconv::ros1 {
namespace {

std::string estop_text(const baxter_core_msgs::AssemblyState& s) {
  using A = baxter_core_msgs::AssemblyState;
  const char* source = s.estop_source == A::ESTOP_SOURCE_USER    ? "the e-stop button"
                       : s.estop_source == A::ESTOP_SOURCE_FAULT ? "a joint fault"
                       : s.estop_source == A::ESTOP_SOURCE_BRAIN ? "a lapse of the main computer's heartbeat"
                                                                 : "an unknown source";
  return std::string("the robot is e-stopped (by ") + source + ")";
}

// roscpp unregisters every topic from the master when its handles close and at exit, each call waiting for the
// answer without a limit: with a master that stopped answering, that wait never ends. Pointing roscpp at a
// loopback port that refuses connections (bound, never listening) makes those calls fail at once instead.
void point_roscpp_at_a_refusing_port() {
  static const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);  // held until exit
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    return;
  ros::M_string remappings;
  remappings["__master"] = "http://127.0.0.1:" + std::to_string(ntohs(a.sin_port));
  ros::master::init(remappings);
}

}  // namespace

struct Ros1Baxter::Impl {
  ros::CallbackQueue queue;  // ours alone, so the spinner below runs only our callbacks
  std::unique_ptr<ros::NodeHandle> node;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Subscriber joints_sub, state_sub, gripper_sub;
  ros::Publisher command_pub, gripper_pub, enable_pub;
  std::string master_uri;

  // Spinner thread only: the publisher's joint name list and where the limb's joints are in it.
  std::array<std::string, kin::kArmDof> names;
  std::vector<std::string> resolved_for;
  std::array<size_t, kin::kArmDof> index{};
  bool resolved = false;

  // Sender thread only: the messages, sized once.
  baxter_core_msgs::JointCommand joint_msg;
  baxter_core_msgs::EndEffectorCommand gripper_msg;

  // Shared, under `mutex`.
  std::mutex mutex;
  std::condition_variable wake;
  bool stopping = false;
  robot::ArmState snapshot;
  bool faulted = false;
  std::string fault;
  bool have_robot_state = false, enabled = false, ever_enabled = false;
  bool have_gripper_id = false;
  uint32_t gripper_id = 0;
  bool calibrate_pending = false, calibrate_sent = false, gripper_calibrated = false;
  bool joint_pending = false;
  kin::JointVector joint_command = kin::JointVector::Zero();
  bool gripper_pending = false, gripper_queued_once = false;
  double gripper_position = 100;
  uint32_t gripper_command_id = 0;
  std::vector<std::string> events;
  std::string last_joint_problem;
  std::string source;           // the node whose joint states are used (callerid), chosen at the first one
  int64_t source_heard_ns = 0;  // CLOCK_MONOTONIC of its newest joint state
  int64_t source_gap_ns = 0;    // Ros1BaxterOptions::source_gap_s
  bool joints_since_enabled = false;
  uint64_t ignored = 0;  // joint states not used: another node's, or refused
  bool master_lost = false;
  std::unique_ptr<MasterProbe> probe;

  // Callers hold `mutex`.
  void set_fault(const std::string& why) {
    if (faulted) return;
    faulted = true;
    fault = why;
    joint_pending = gripper_pending = calibrate_pending = false;
    events.push_back("fault: " + why + "; sending nothing more");
    wake.notify_all();
  }
  void joint_problem(const std::string& why) {
    ++ignored;
    if (why == last_joint_problem) return;
    last_joint_problem = why;
    events.push_back("ignoring joint state: " + why);
  }

  // One publisher of joint states, chosen at the first one and then held (ROS 1 names the publishing node in
  // each connection's header). Another node's joint state is never used: while the chosen node is live (heard
  // within source_gap_s, or still connected beside the other) it is a fault, since two sources of the arm's
  // position mean the operator must look. A chosen node that went silent and disconnected (a restarted
  // driver: the other is now the only publisher) is replaced by the other.
  bool accept_source(const std::string& from, int64_t arrival) {
    const uint32_t publishers = joints_sub.getNumPublishers();  // roscpp's lock, not ours
    std::lock_guard lock(mutex);
    if (source.empty()) {
      source = from;
      events.push_back(std::string("joint states from ") + from);
    }
    if (from == source) {
      source_heard_ns = arrival;
      return true;
    }
    const double silent_s = static_cast<double>(arrival - source_heard_ns) * 1e-9;
    if (arrival - source_heard_ns > source_gap_ns && publishers <= 1) {
      char line[96];
      std::snprintf(line, sizeof line, " (%.2f s silent, disconnected)", silent_s);
      events.push_back("joint states now from " + from + ": " + source + " is gone" + line);
      source = from;
      source_heard_ns = arrival;
      return true;
    }
    ++ignored;
    char line[160];
    std::snprintf(line, sizeof line, " (last heard %.2f s before, %u publishers connected)", silent_s, publishers);
    set_fault(std::string("two publishers of ") + kJointStates + ": " + source + ", the one in use, and " + from +
              line);
    return false;
  }

  void on_joints(const ros::MessageEvent<sensor_msgs::JointState const>& event) {
    // Arrival time on our own monotonic clock: the robot's clock is not ours, and the watchdog judges what we
    // received.
    const int64_t arrival = clock::monotonic_ns();
    if (!accept_source(event.getPublisherName(), arrival)) return;
    const sensor_msgs::JointState& m = *event.getConstMessage();
    if (m.position.size() != m.name.size()) {
      std::lock_guard lock(mutex);
      joint_problem("joint state has " + std::to_string(m.name.size()) + " names but " +
                    std::to_string(m.position.size()) + " positions");
      return;
    }
    if (!resolved || m.name != resolved_for) {
      resolved = false;
      for (size_t k = 0; k < m.name.size(); ++k)
        for (size_t j = k + 1; j < m.name.size(); ++j)
          if (m.name[k] == m.name[j]) {
            std::lock_guard lock(mutex);
            joint_problem("joint state names " + m.name[k] + " twice");
            return;
          }
      for (size_t i = 0; i < names.size(); ++i) {
        size_t k = 0;
        while (k < m.name.size() && m.name[k] != names[i]) ++k;
        if (k == m.name.size()) {
          std::lock_guard lock(mutex);
          joint_problem("joint state lacks " + names[i]);
          return;
        }
        index[i] = k;
      }
      resolved_for = m.name;
      resolved = true;
    }
    kin::JointVector q;
    for (size_t i = 0; i < names.size(); ++i) {
      q[static_cast<Eigen::Index>(i)] = m.position[index[i]];
      if (!std::isfinite(q[static_cast<Eigen::Index>(i)])) {
        std::lock_guard lock(mutex);
        joint_problem("joint state has a non-finite " + names[i]);
        return;
      }
    }
    std::lock_guard lock(mutex);
    for (size_t i = 0; i < names.size(); ++i) snapshot.q[i] = q[static_cast<Eigen::Index>(i)];
    snapshot.joints_ns = arrival;
    // The controller commands from the joints it reads: they count only once the robot takes commands, so
    // the first command is the pose measured after enabling, however long enabling took.
    if (ever_enabled) joints_since_enabled = true;
    snapshot.have_joints = joints_since_enabled;
  }

  void on_state(const baxter_core_msgs::AssemblyState& s) {
    std::lock_guard lock(mutex);
    if (!have_robot_state)
      events.push_back(std::string("robot state: ") + (s.enabled ? "enabled" : "disabled") +
                       (s.stopped ? ", stopped" : "") + (s.error ? ", error" : ""));
    have_robot_state = true;
    if (s.stopped) set_fault(estop_text(s));
    else if (s.error) set_fault("the robot reports an error");
    else if (ever_enabled && !s.enabled) set_fault("the robot was disabled");
    enabled = s.enabled;
    if (s.enabled && !ever_enabled) {
      ever_enabled = true;
      events.push_back("robot enabled");
    }
    wake.notify_all();
  }

  void on_gripper(const baxter_core_msgs::EndEffectorState& g) {
    using E = baxter_core_msgs::EndEffectorState;
    const int64_t arrival = clock::monotonic_ns();
    std::lock_guard lock(mutex);
    if (!have_gripper_id || g.id != gripper_id) {
      char line[96];
      std::snprintf(line, sizeof line, "gripper id %u (%scalibrated)", g.id,
                    g.calibrated == E::STATE_TRUE ? "" : "not ");
      events.emplace_back(line);
    }
    have_gripper_id = true;
    gripper_id = g.id;
    const bool calibrated_now = g.calibrated == E::STATE_TRUE;
    if (calibrated_now && !gripper_calibrated) wake.notify_all();  // a goal may be waiting for it
    gripper_calibrated = calibrated_now;
    if (g.calibrated == E::STATE_FALSE && !calibrate_sent && !faulted) {
      calibrate_pending = true;
      wake.notify_all();
    }
    if (std::isfinite(g.position)) {
      snapshot.gripper_position = g.position;
      snapshot.gripper_moving = g.moving == E::STATE_TRUE;
      snapshot.gripper_ns = arrival;
      snapshot.have_gripper = true;
    }
  }
};

Ros1Baxter::Ros1Baxter(Ros1BaxterOptions options) : options_(std::move(options)), impl_(std::make_unique<Impl>()) {}

Ros1Baxter::~Ros1Baxter() {
  try {
    deactivate();
  } catch (...) {  // a destructor does not throw; deactivate() only stops threads and closes topics
  }
}

void Ros1Baxter::configure(const robot::JointLayout& layout) {
  if (active_) throw Error("ros1: configure() while active");
  robot::check_layout(layout, name());
  if (layout.arm != "left" && layout.arm != "right")
    throw Error("ros1: limb '" + layout.arm + "': Baxter's limbs are 'left' and 'right'");
  const kin::Limb limb = kin::parse_limb(layout.arm);
  const kin::ArmModel arm = kin::baxter_arm(limb);
  bool baxter = layout.joints.size() == static_cast<size_t>(kin::kArmDof);
  for (int i = 0; baxter && i < kin::kArmDof; ++i) baxter = layout.joints[static_cast<size_t>(i)] == arm.joint_name(i);
  if (!baxter) {
    std::string asked;
    for (const std::string& j : layout.joints) asked += (asked.empty() ? "" : ", ") + j;
    throw Error("ros1: Baxter's " + layout.arm + " limb has the joints " + arm.joint_name(0) + " … " +
                arm.joint_name(kin::kArmDof - 1) + " (7, in order); the layout names " +
                std::to_string(layout.joints.size()) + ": " + asked);
  }
  limb_ = limb;
  layout_ = layout;
  impl_->snapshot.q.resize(layout.joints.size());
  lower_ = arm.lower();
  upper_ = arm.upper();
  for (int i = 0; i < kin::kArmDof; ++i) impl_->names[static_cast<size_t>(i)] = arm.joint_name(i);
  impl_->joint_msg.mode = baxter_core_msgs::JointCommand::POSITION_MODE;
  impl_->joint_msg.names.assign(impl_->names.begin(), impl_->names.end());
  impl_->joint_msg.command.assign(kin::kArmDof, 0.0);
  impl_->gripper_msg.command = baxter_core_msgs::EndEffectorCommand::CMD_GO;
  impl_->gripper_msg.sender = "grconv_controller";
  impl_->gripper_msg.args.reserve(64);
  configured_ = true;
}

void Ros1Baxter::activate() {
  if (!configured_) throw Error("ros1: activate() before configure()");
  if (active_) return;
  init_node(options_.node_name);
  Impl& m = *impl_;
  m.master_uri = ros::master::getURI();
  m.probe = std::make_unique<MasterProbe>(m.master_uri, ros::this_node::getName());
  if (std::string why; !m.probe->answers(options_.master_timeout_s, why))
    throw Error("ros1: no ROS master answers at " + m.master_uri + " (" + why +
                "; set ROS_MASTER_URI, and ROS_IP to this machine's address on the robot's network)");
  // roscpp's registrations retry a master that refuses for this long at most (one that accepts and never
  // answers is the probe's to find, just before and then every master_check_period_s).
  ros::master::setRetryTimeout(ros::WallDuration(options_.master_timeout_s));
  m.source_gap_ns = static_cast<int64_t>(options_.source_gap_s * 1e9);
  m.node = std::make_unique<ros::NodeHandle>();
  m.node->setCallbackQueue(&m.queue);
  const ros::TransportHints no_delay = ros::TransportHints().tcpNoDelay();  // small messages at 100 Hz
  m.joints_sub = m.node->subscribe(kJointStates, 4, &Impl::on_joints, &m, no_delay);
  m.state_sub = m.node->subscribe(kRobotState, 4, &Impl::on_state, &m, no_delay);
  m.command_pub = m.node->advertise<baxter_core_msgs::JointCommand>(joint_command_topic(limb_), 4);
  if (layout_.gripper) {  // unclaimed, the gripper is left alone: not heard, never calibrated or commanded
    m.gripper_sub = m.node->subscribe(gripper_state_topic(limb_), 4, &Impl::on_gripper, &m, no_delay);
    m.gripper_pub = m.node->advertise<baxter_core_msgs::EndEffectorCommand>(gripper_command_topic(limb_), 4);
  }
  m.enable_pub = m.node->advertise<std_msgs::Bool>(kSuperEnable, 1, /*latch=*/true);
  m.spinner = std::make_unique<ros::AsyncSpinner>(1, &m.queue);
  m.spinner->start();
  {
    std::lock_guard lock(m.mutex);
    m.stopping = false;
  }
  activated_ns_ = clock::monotonic_ns();
  sender_ = std::thread([this] { sender_loop(); });
  master_watch_ = std::thread([this] { master_loop(); });
  active_ = true;
}

bool Ros1Baxter::read(int64_t, robot::ArmState& state) {
  Impl& m = *impl_;
  const int64_t now_ns = clock::monotonic_ns();  // the stamps' clock
  std::lock_guard lock(m.mutex);
  // Without /robot/state nobody would tell us of an e-stop: no state, no commands. An RSDK 1.1 robot's
  // AssemblyState (no `ready`) has another md5, so roscpp never connects it and we end up here.
  if (!m.have_robot_state && !m.faulted &&
      now_ns - activated_ns_ > static_cast<int64_t>(options_.robot_state_timeout_s * 1e9)) {
    char why[256];
    std::snprintf(why, sizeof why,
                  "no %s (baxter_core_msgs/AssemblyState) within %.1f s: is this the robot's master, and is the robot "
                  "on RSDK 1.2 (older AssemblyStates have another md5)?",
                  kRobotState, options_.robot_state_timeout_s);
    m.set_fault(why);
  }
  state = m.snapshot;
  if (m.faulted && fault_seen_.empty()) fault_seen_ = m.fault;  // once, at the fault
  return !m.faulted;
}

void Ros1Baxter::write(const robot::ArmCommand& command, int64_t) {
  if (!active_) throw Error("ros1: write() while not active");
  robot::check_command(command, layout_, "ros1");
  if (command.send_joints) {
    for (int i = 0; i < kin::kArmDof; ++i) {
      const double v = command.q[static_cast<size_t>(i)];
      if (v < lower_[i] - 1e-9 || v > upper_[i] + 1e-9)
        throw Error("ros1: set-point " + std::to_string(v) + " rad for " + impl_->names[static_cast<size_t>(i)] +
                    " is outside its limits");
    }
  }
  Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  if (m.faulted) throw Error("ros1: " + m.fault);
  if (command.send_joints) {
    m.joint_command = Eigen::Map<const kin::JointVector>(command.q.data());
    m.joint_pending = true;
  }
  // The gripper gets one `go` per new goal, not one per period.
  if (command.send_gripper && (!m.gripper_queued_once || command.gripper_command_id != m.gripper_command_id ||
                               command.gripper_position != m.gripper_position)) {
    m.gripper_position = command.gripper_position;
    m.gripper_command_id = command.gripper_command_id;
    m.gripper_pending = m.gripper_queued_once = true;
  }
  if (m.joint_pending || m.gripper_pending) m.wake.notify_all();
}

void Ros1Baxter::sender_loop() {
  Impl& m = *impl_;
  using Clock = std::chrono::steady_clock;
  auto next_enable = Clock::now();
  std::unique_lock lock(m.mutex);
  while (!m.stopping) {
    // set_super_enable is repeated until the robot says it is enabled, and never again after that or a fault.
    const bool enabling = !m.ever_enabled && !m.faulted;
    const auto until = enabling ? next_enable : Clock::now() + std::chrono::hours(1);
    m.wake.wait_until(lock, until, [&] {
      // The gripper takes commands once it has reported its id and the robot is enabled; goals wait for
      // its calibration to finish (a goal sent while it calibrates would be lost).
      const bool gripper_ready = m.have_gripper_id && m.ever_enabled;
      return m.stopping || m.joint_pending || (m.gripper_pending && gripper_ready && m.gripper_calibrated) ||
             (m.calibrate_pending && gripper_ready) || (!m.ever_enabled && !m.faulted && Clock::now() >= next_enable);
    });
    if (m.stopping) break;
    if (m.faulted) continue;
    if (!m.ever_enabled && Clock::now() >= next_enable) {
      lock.unlock();
      std_msgs::Bool on;
      on.data = true;
      m.enable_pub.publish(on);
      lock.lock();
      next_enable = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(options_.enable_repeat_s));
    }
    if (m.joint_pending && !m.ever_enabled) m.joint_pending = false;  // a disabled robot ignores them anyway
    if (m.joint_pending) {
      for (int i = 0; i < kin::kArmDof; ++i) m.joint_msg.command[static_cast<size_t>(i)] = m.joint_command[i];
      m.joint_pending = false;
      lock.unlock();
      m.command_pub.publish(m.joint_msg);
      lock.lock();
    }
    if (m.calibrate_pending && m.have_gripper_id && m.ever_enabled && !m.faulted) {
      baxter_core_msgs::EndEffectorCommand calibrate;
      calibrate.id = m.gripper_id;
      calibrate.command = baxter_core_msgs::EndEffectorCommand::CMD_CALIBRATE;
      calibrate.sender = m.gripper_msg.sender;
      m.calibrate_pending = false;
      m.calibrate_sent = true;
      m.events.push_back("gripper not calibrated: sent calibrate");
      lock.unlock();
      m.gripper_pub.publish(calibrate);
      lock.lock();
    }
    if (m.gripper_pending && m.have_gripper_id && m.ever_enabled && m.gripper_calibrated && !m.faulted) {
      char args[64];
      std::snprintf(args, sizeof args, "{\"position\": %.2f}", m.gripper_position);
      m.gripper_msg.id = m.gripper_id;
      m.gripper_msg.args.assign(args);
      m.gripper_msg.sequence = m.gripper_command_id;
      m.gripper_pending = false;
      lock.unlock();
      m.gripper_pub.publish(m.gripper_msg);
      lock.lock();
    }
  }
}

void Ros1Baxter::master_loop() {
  Impl& m = *impl_;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.master_check_period_s));
  std::unique_lock lock(m.mutex);
  while (!m.stopping) {
    m.wake.wait_for(lock, period, [&] { return m.stopping; });
    if (m.stopping) break;
    lock.unlock();
    // Our own XML-RPC call with a deadline (roscpp's has none), on its own thread so that even the deadline
    // never stalls the control loop.
    std::string why;
    const bool alive = m.probe->answers(options_.master_timeout_s, why);
    lock.lock();
    if (!alive && !m.master_lost) {
      m.master_lost = true;
      m.set_fault("lost the ROS master at " + m.master_uri + ": " + why);
    }
  }
}

void Ros1Baxter::deactivate() {
  if (!active_) return;
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.mutex);
    m.stopping = true;
    m.wake.notify_all();
  }
  if (sender_.joinable()) sender_.join();
  if (master_watch_.joinable()) master_watch_.join();
  bool master_lost;
  {
    std::lock_guard lock(m.mutex);
    master_lost = m.master_lost;
  }
  // Closing the topics unregisters them from the master: never wait on one that stopped answering (asked once
  // more here, since a stop, a signal or --timeout may come before the watch thread has noticed).
  if (std::string why; !master_lost && !m.probe->answers(options_.master_timeout_s, why)) master_lost = true;
  if (master_lost) point_roscpp_at_a_refusing_port();
  m.spinner->stop();
  m.joints_sub.shutdown();
  m.state_sub.shutdown();
  m.gripper_sub.shutdown();
  m.command_pub.shutdown();
  m.gripper_pub.shutdown();
  m.enable_pub.shutdown();
  active_ = false;
}

uint64_t Ros1Baxter::joint_states_ignored() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->ignored;
}

std::vector<std::string> Ros1Baxter::drain_events() {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::string> out;
  out.swap(impl_->events);
  return out;
}

uint32_t Ros1Baxter::gripper_id() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->gripper_id;
}

bool Ros1Baxter::robot_enabled() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->enabled;
}

namespace {
// As roscpp's MessageDeserializer: a message that does not deserialise is logged and dropped.
template <class Message>
bool deserialize(const uint8_t* data, size_t size, Message& m) {
  ros::serialization::IStream in(const_cast<uint8_t*>(data), uint32_t(size));
  try {
    ros::serialization::deserialize(in, m);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}
}  // namespace

bool Ros1Baxter::deliver_serialized(Topic topic, const uint8_t* data, size_t size) {
  switch (topic) {
    case Topic::joint_states: {
      const auto m = boost::make_shared<sensor_msgs::JointState>();
      if (!deserialize(data, size, *m)) return false;
      // As from one publishing node (the connection header's callerid), the robot's.
      const auto header = boost::make_shared<ros::M_string>();
      (*header)["callerid"] = "/robot";
      impl_->on_joints(ros::MessageEvent<sensor_msgs::JointState const>(m, header, ros::Time()));
      return true;
    }
    case Topic::robot_state: {
      baxter_core_msgs::AssemblyState m;
      if (!deserialize(data, size, m)) return false;
      impl_->on_state(m);
      return true;
    }
    case Topic::gripper_state: {
      baxter_core_msgs::EndEffectorState m;
      if (!deserialize(data, size, m)) return false;
      impl_->on_gripper(m);
      return true;
    }
  }
  return false;
}

}  // namespace grconv::ros1
