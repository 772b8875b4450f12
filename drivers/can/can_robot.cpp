#include "drivers/can/can_robot.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/can/seqpacket_transport.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/can/socketcan_transport.hpp"

namespace grconv::can {

CanRobot::CanRobot(std::unique_ptr<CanTransport> transport, BusConfig config, std::unique_ptr<DriveSimProcess> sim)
    : sim_(std::move(sim)), transport_(std::move(transport)) {
  if (!transport_ && sim_) {
    // The simulator owns its end of the socketpair: borrow it (it outlives the master, see the destructor).
    master_ = std::make_unique<Cia402Master>(sim_->bus(), std::move(config));
  } else if (transport_) {
    master_ = std::make_unique<Cia402Master>(*transport_, std::move(config));
  } else {
    throw CanError(CanErrorKind::bad_argument, "can arm: no bus");
  }
  targets_.assign(master_->config().nodes.size(), 0.0);
  positions_.assign(master_->config().nodes.size(), 0.0);
  for (std::size_t i = 0; i < master_->config().nodes.size(); ++i)
    if (master_->config().nodes[i].name.ends_with("_gripper")) gripper_index_ = static_cast<int>(i);
}

CanRobot::~CanRobot() {
  master_.reset();  // stops the cycle thread before the bus goes away
  transport_.reset();
  sim_.reset();
}

std::vector<std::string> CanRobot::hardware_joints() const {
  std::vector<std::string> joints;
  for (std::size_t i = 0; i < master_->config().nodes.size(); ++i)
    if (static_cast<int>(i) != gripper_index_) joints.push_back(master_->config().nodes[i].name);
  return joints;
}

void CanRobot::configure(const robot::JointLayout& layout) {
  if (active_) throw CanError(CanErrorKind::bad_argument, "can arm: configure while active");
  try {
    robot::check_layout(layout, name());
  } catch (const Error& e) {
    throw CanError(CanErrorKind::config, e.what());
  }
  const BusConfig& cfg = master_->config();
  const auto nodes = [&] {
    std::string list;
    for (const NodeConfig& n : cfg.nodes) list += (list.empty() ? "" : ", ") + n.name;
    return list;
  };
  std::vector<int> mapping;
  for (const std::string& joint : layout.joints) {
    const int idx = cfg.find(joint);
    if (idx < 0 || idx == gripper_index_)
      throw CanError(CanErrorKind::config, "can arm: joint '" + joint + "' is not a node of the bus (" + nodes() + ")");
    mapping.push_back(idx);
  }
  if (layout.gripper && gripper_index_ < 0)
    throw CanError(CanErrorKind::config,
                   "can arm: the layout claims a gripper, but the bus has no *_gripper node (" + nodes() + ")");
  master_->configure();
  layout_ = layout;
  node_of_joint_ = std::move(mapping);
  configured_ = true;
}

void CanRobot::activate() {
  if (!configured_) throw CanError(CanErrorKind::bad_argument, "can arm: activate before configure");
  master_->activate();
  if (!master_->read_positions(targets_))
    throw CanError(CanErrorKind::timeout, "can arm: drives enabled but not every one reported its position");
  // Hold every node where it is until told otherwise; targets inside the limits (a drive may sit a count out).
  const BusConfig& cfg = master_->config();
  for (std::size_t i = 0; i < targets_.size(); ++i)
    targets_[i] = std::clamp(targets_[i], cfg.nodes[i].min, cfg.nodes[i].max);
  if (layout_.gripper) gripper_goal_ = gripper_percent(targets_[static_cast<std::size_t>(gripper_index_)]);
  fault_.clear();
  active_ = true;
}

double CanRobot::gripper_percent(double position) const {
  const NodeConfig& g = master_->config().nodes[static_cast<std::size_t>(gripper_index_)];
  return std::clamp(100.0 * (position - g.min) / (g.max - g.min), 0.0, 100.0);
}

bool CanRobot::read(int64_t /*now_ns*/, robot::ArmState& state) {
  if (!configured_) throw CanError(CanErrorKind::bad_argument, "can arm: read before configure");
  if (master_->mode() == MasterMode::stopped) {
    if (fault_.empty()) {  // once: the master's reason, as its refusals name it
      const MasterSnapshot s = master_->snapshot();
      fault_ = std::string(to_string(s.stop_kind)) + ": safe stop: " + s.stop_reason;
    }
    return false;
  }
  state.q.resize(node_of_joint_.size());
  if (master_->read_positions(positions_)) {  // every drive has reported at least once
    for (std::size_t j = 0; j < node_of_joint_.size(); ++j)
      state.q[j] = positions_[static_cast<std::size_t>(node_of_joint_[j])];
    state.joints_ns = clock::monotonic_ns();
    state.have_joints = true;
  }
  if (layout_.gripper) {
    state.gripper_position = gripper_percent(positions_[static_cast<std::size_t>(gripper_index_)]);
    state.gripper_moving = std::abs(state.gripper_position - gripper_goal_) > 1.0;
    state.gripper_ns = clock::monotonic_ns();
    state.have_gripper = true;
  }
  return true;
}

void CanRobot::write(const robot::ArmCommand& command, int64_t /*now_ns*/) {
  if (!active_) throw CanError(CanErrorKind::bad_argument, "can arm: write while not active");
  robot::check_command(command, layout_, name());
  if (!command.send_joints && !command.send_gripper) return;
  const std::size_t gripper = static_cast<std::size_t>(gripper_index_);
  // The targets as they stand, so that a refusal leaves them as last accepted.
  const std::size_t joints = node_of_joint_.size();
  double kept[robot::kMaxJoints + 1];
  for (std::size_t j = 0; j < joints; ++j) {
    const std::size_t n = static_cast<std::size_t>(node_of_joint_[j]);
    kept[j] = targets_[n];
    if (command.send_joints) targets_[n] = command.q[j];
  }
  if (command.send_gripper) {
    const NodeConfig& g = master_->config().nodes[gripper];
    kept[joints] = targets_[gripper];
    targets_[gripper] = g.min + (g.max - g.min) * command.gripper_position / 100.0;
  }
  try {
    master_->set_targets(targets_);  // checks limits and the master's state; throws in safe stop
  } catch (const CanError&) {
    for (std::size_t j = 0; j < joints; ++j) targets_[static_cast<std::size_t>(node_of_joint_[j])] = kept[j];
    if (command.send_gripper) targets_[gripper] = kept[joints];
    throw;
  }
  if (command.send_gripper) gripper_goal_ = command.gripper_position;
}

void CanRobot::deactivate() {
  if (!active_) return;
  active_ = false;
  if (master_->mode() == MasterMode::stopped) return;  // safe stop has already halted every drive
  master_->deactivate();
}

std::unique_ptr<CanRobot> make_can_robot(const std::string& where, const std::string& config_path,
                                         const std::string& baxter_limb) {
  const std::string path = config_path.empty() ? default_bus_config_path(baxter_limb) : config_path;
  BusConfig config = load_bus_config(path);
  if (where.empty())
    throw CanError(CanErrorKind::bad_argument, "--joint-sink can:WHERE needs an interface, 'sim' or 'unix:ADDR'");
  if (where == "sim") {
    auto sim = std::make_unique<DriveSimProcess>(DriveSimProcess::Options{{}, path, {}});
    return std::make_unique<CanRobot>(nullptr, std::move(config), std::move(sim));
  }
  if (where.starts_with("unix:"))
    return std::make_unique<CanRobot>(SeqpacketTransport::connect(where.substr(5)), std::move(config));
  return std::make_unique<CanRobot>(std::make_unique<SocketCanTransport>(where), std::move(config));
}

}  // namespace grconv::can
