#include "drivers/can/can_joint_sink.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/can/seqpacket_transport.hpp"
#include "drivers/can/socketcan_transport.hpp"

namespace grconv::can {

CanJointSink::CanJointSink(std::unique_ptr<CanTransport> transport, BusConfig config,
                           std::unique_ptr<DriveSimProcess> sim)
    : sim_(std::move(sim)), transport_(std::move(transport)) {
  if (!transport_ && sim_) {
    // The simulator owns its end of the socketpair: borrow it (it outlives the master, see the destructor).
    master_ = std::make_unique<Cia402Master>(sim_->bus(), std::move(config));
  } else if (transport_) {
    master_ = std::make_unique<Cia402Master>(*transport_, std::move(config));
  } else {
    throw CanError(CanErrorKind::bad_argument, "can joint sink: no bus");
  }
  targets_.assign(master_->config().nodes.size(), 0.0);
  positions_.assign(master_->config().nodes.size(), 0.0);
  for (std::size_t i = 0; i < master_->config().nodes.size(); ++i) {
    const std::string& n = master_->config().nodes[i].name;
    if (n.size() >= 8 && n.compare(n.size() - 8, 8, "_gripper") == 0) gripper_index_ = static_cast<int>(i);
  }
}

CanJointSink::~CanJointSink() {
  master_.reset();  // stops the cycle thread before the bus goes away
  transport_.reset();
  sim_.reset();
}

void CanJointSink::configure(std::span<const std::string> joint_names) {
  if (active_) throw CanError(CanErrorKind::bad_argument, "can joint sink: configure while active");
  robot::check_joint_names(joint_names);
  const BusConfig& cfg = master_->config();
  std::vector<int> mapping;
  for (const std::string& joint : joint_names) {
    const int idx = cfg.find(joint);
    if (idx < 0) {
      std::string nodes;
      for (const NodeConfig& n : cfg.nodes) nodes += (nodes.empty() ? "" : ", ") + n.name;
      throw CanError(CanErrorKind::config, "can joint sink: joint '" + joint + "' is not a node of the bus (" + nodes + ")");
    }
    mapping.push_back(idx);
  }
  master_->configure();
  node_of_joint_ = std::move(mapping);
  configured_ = true;
}

void CanJointSink::activate() {
  if (!configured_) throw CanError(CanErrorKind::bad_argument, "can joint sink: activate before configure");
  master_->activate();
  if (!master_->read_positions(targets_))
    throw CanError(CanErrorKind::timeout, "can joint sink: drives enabled but not every one reported its position");
  // Hold every node where it is until told otherwise; targets inside the limits (a drive may sit a count out).
  const BusConfig& cfg = master_->config();
  for (std::size_t i = 0; i < targets_.size(); ++i) targets_[i] = std::clamp(targets_[i], cfg.nodes[i].min, cfg.nodes[i].max);
  active_ = true;
}

void CanJointSink::write(std::span<const double> positions, int64_t /*t_ns*/) {
  if (!active_) throw CanError(CanErrorKind::bad_argument, "can joint sink: write while not active");
  robot::check_positions(positions, node_of_joint_.size(), name());
  for (std::size_t j = 0; j < positions.size(); ++j) targets_[static_cast<std::size_t>(node_of_joint_[j])] = positions[j];
  master_->set_targets(targets_);  // checks limits and the master's state; throws in safe stop
}

void CanJointSink::write_gripper(double percent_open) {
  if (gripper_index_ < 0) throw CanError(CanErrorKind::config, "can joint sink: the bus has no *_gripper node");
  if (!active_) throw CanError(CanErrorKind::bad_argument, "can joint sink: write_gripper while not active");
  if (!std::isfinite(percent_open) || percent_open < 0 || percent_open > 100)
    throw CanError(CanErrorKind::bad_argument, "gripper position " + std::to_string(percent_open) + " outside 0..100");
  const NodeConfig& g = master_->config().nodes[static_cast<std::size_t>(gripper_index_)];
  targets_[static_cast<std::size_t>(gripper_index_)] = g.min + (g.max - g.min) * percent_open / 100.0;
  master_->set_targets(targets_);
}

double CanJointSink::read_gripper() const {
  if (gripper_index_ < 0) throw CanError(CanErrorKind::config, "can joint sink: the bus has no *_gripper node");
  master_->read_positions(positions_);
  const NodeConfig& g = master_->config().nodes[static_cast<std::size_t>(gripper_index_)];
  return std::clamp(100.0 * (positions_[static_cast<std::size_t>(gripper_index_)] - g.min) / (g.max - g.min), 0.0, 100.0);
}

bool CanJointSink::read_positions(std::span<double> out) const {
  if (out.size() != node_of_joint_.size())
    throw CanError(CanErrorKind::bad_argument, "can joint sink: " + std::to_string(out.size()) + " slots for " +
                                                   std::to_string(node_of_joint_.size()) + " joints");
  const bool all = master_->read_positions(positions_);
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = positions_[static_cast<std::size_t>(node_of_joint_[j])];
  return all;
}

void CanJointSink::deactivate() {
  if (!active_) return;
  active_ = false;
  master_->deactivate();
}

std::unique_ptr<CanJointSink> make_can_joint_sink(const std::string& where, const std::string& config_path,
                                                  const std::string& limb) {
  const std::string path = config_path.empty() ? default_bus_config_path(limb) : config_path;
  BusConfig config = load_bus_config(path);
  if (where.empty()) throw CanError(CanErrorKind::bad_argument, "--joint-sink can:WHERE needs an interface, 'sim' or 'unix:ADDR'");
  if (where == "sim") {
    auto sim = std::make_unique<DriveSimProcess>(DriveSimProcess::Options{{}, path, {}});
    return std::make_unique<CanJointSink>(nullptr, std::move(config), std::move(sim));
  }
  if (where.rfind("unix:", 0) == 0) return std::make_unique<CanJointSink>(SeqpacketTransport::connect(where.substr(5)), std::move(config));
  return std::make_unique<CanJointSink>(std::make_unique<SocketCanTransport>(where), std::move(config));
}

}  // namespace grconv::can
