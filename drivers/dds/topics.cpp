#include "drivers/dds/topics.hpp"

#include <array>
#include <string>

namespace grconv::topics {

std::span<const TopicInfo> known_topics() {
  static constexpr std::array<TopicInfo, 9> table{{
      {kGrasps, MessageType::grasp_array, kGraspsQos},
      {kStatus, MessageType::edge_status, kStatusQos},
      {kLeftJointCommand, MessageType::joint_command, kCommandQos},
      {kRightJointCommand, MessageType::joint_command, kCommandQos},
      {kJointStates, MessageType::joint_state, kStateQos},
      {kLeftGripperCommand, MessageType::gripper_command, kCommandQos},
      {kLeftGripperState, MessageType::gripper_state, kStateQos},
      {kRightGripperCommand, MessageType::gripper_command, kCommandQos},
      {kRightGripperState, MessageType::gripper_state, kStateQos},
  }};
  return table;
}

const TopicInfo* find_topic(std::string_view name) {
  std::string dds_name(name);
  if (!dds_name.starts_with("rt/")) dds_name = "rt/" + std::string(name.starts_with('/') ? name.substr(1) : name);
  for (const TopicInfo& t : known_topics())
    if (dds_name == t.name) return &t;
  return nullptr;
}

}  // namespace grconv::topics
