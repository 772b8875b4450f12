#include "drivers/dds/topics.hpp"

#include <array>
#include <string>

#include "model/base/error.hpp"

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

namespace {

std::string to_dds_name(std::string_view name) {
  if (name.starts_with("rt/")) return std::string(name);
  return "rt/" + std::string(name.starts_with('/') ? name.substr(1) : name);
}

bool is_token_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace

const TopicInfo* find_topic(std::string_view name) {
  const std::string dds_name = to_dds_name(name);
  for (const TopicInfo& t : known_topics())
    if (dds_name == t.name) return &t;
  return nullptr;
}

std::string normalize_namespace(std::string_view ns) {
  const std::string given(ns);
  if (ns.empty() || ns == "/") return {};
  if (ns.starts_with('/')) ns.remove_prefix(1);
  if (ns.ends_with('/')) ns.remove_suffix(1);
  if (ns.empty()) throw Error("namespace '" + given + "': empty token ('//')");
  // ROS 2 caps a topic name near 255 characters (RMW_TOPIC_MAX_NAME_LENGTH): leave room for ours below it.
  if (ns.size() > 128) throw Error("namespace '" + given + "': longer than 128 characters");
  size_t token_start = 0;
  for (size_t i = 0; i <= ns.size(); ++i) {
    if (i < ns.size() && ns[i] != '/') {
      if (!is_token_char(ns[i]))
        throw Error("namespace '" + given + "': only letters, digits, '_' and '/' are allowed (as in ROS 2)");
      continue;
    }
    if (i == token_start) throw Error("namespace '" + given + "': empty token ('//')");
    if (ns[token_start] >= '0' && ns[token_start] <= '9')
      throw Error("namespace '" + given + "': a token must not start with a digit (as in ROS 2)");
    token_start = i + 1;
  }
  return std::string(ns);
}

std::string in_namespace(std::string_view ns, std::string_view topic) {
  const std::string n = normalize_namespace(ns);
  if (n.empty()) return std::string(topic);
  if (!topic.starts_with("rt/")) throw Error("in_namespace: '" + std::string(topic) + "' is not a DDS topic name");
  return "rt/" + n + "/" + std::string(topic.substr(3));
}

std::optional<NamedTopic> resolve_topic(std::string_view name) {
  const std::string dds_name = to_dds_name(name);
  for (const TopicInfo& t : known_topics()) {
    const std::string_view base = std::string_view(t.name).substr(3);  // "grconv/grasps"
    if (dds_name == t.name) return NamedTopic{dds_name, &t};
    // rt/<ns>/<base> with a valid namespace
    const std::string_view rest = std::string_view(dds_name).substr(3);
    if (rest.size() <= base.size() + 1 || !rest.ends_with(base) || rest[rest.size() - base.size() - 1] != '/') continue;
    try {
      if (!normalize_namespace(rest.substr(0, rest.size() - base.size() - 1)).empty()) return NamedTopic{dds_name, &t};
    } catch (const Error&) {
    }
  }
  return std::nullopt;
}

}  // namespace grconv::topics
