#pragma once
// JointCommandSink over DDS: Baxter's JointCommand in position mode on rt/robot/limb/<limb>/joint_command
// (reliable, keep-last 1: the newest set-point wins). The sample's source timestamp is write()'s t_ns;
// receivers judge freshness by it (JointCommand has no header).
#include <memory>

#include "drivers/dds/messages.hpp"
#include "drivers/robot/joint_sink.hpp"

namespace grconv::robot {

class DdsJointCommandSink final : public JointCommandSink {
 public:
  DdsJointCommandSink(const dds::Participant& participant, std::string topic);

  void configure(std::span<const std::string> joint_names) override;
  void activate() override;
  void write(std::span<const double> positions, int64_t t_ns) override;
  void deactivate() override;
  const char* name() const override { return "dds joint sink"; }

  const std::string& topic() const { return topic_; }
  uint32_t matched_readers() const;

 private:
  const dds::Participant& participant_;
  std::string topic_;
  std::unique_ptr<dds::Writer<msg::JointCommand>> writer_;
  msg::JointCommand message_;  // names fixed at configure; commands overwritten in place
  bool active_ = false;
};

}  // namespace grconv::robot
