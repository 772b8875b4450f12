#include "drivers/robot/dds_joint_sink.hpp"

#include <algorithm>

#include "drivers/dds/topics.hpp"
#include "model/base/error.hpp"

namespace grconv::robot {

DdsJointCommandSink::DdsJointCommandSink(const dds::Participant& participant, std::string topic)
    : participant_(participant), topic_(std::move(topic)) {}

void DdsJointCommandSink::configure(std::span<const std::string> joint_names) {
  if (active_) throw Error("dds joint sink: configure while active");
  check_joint_names(joint_names);
  message_.mode = msg::JointCommand::position;
  message_.names.assign(joint_names.begin(), joint_names.end());
  message_.command.assign(joint_names.size(), 0.0);
}

void DdsJointCommandSink::activate() {
  if (message_.names.empty()) throw Error("dds joint sink: activate before configure");
  if (!writer_) writer_ = std::make_unique<dds::Writer<msg::JointCommand>>(participant_, topic_, topics::kCommandQos);
  active_ = true;
}

void DdsJointCommandSink::write(std::span<const double> positions, int64_t t_ns) {
  if (!active_) throw Error("dds joint sink: write while not active");
  check_positions(positions, message_.names.size(), name());
  std::copy(positions.begin(), positions.end(), message_.command.begin());
  writer_->write(message_, t_ns);
}

void DdsJointCommandSink::deactivate() { active_ = false; }

uint32_t DdsJointCommandSink::matched_readers() const { return writer_ ? writer_->matched_readers() : 0; }

}  // namespace grconv::robot
