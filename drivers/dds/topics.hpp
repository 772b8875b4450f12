#pragma once
// The topics of docs/contract.md, "DDS" and the QoS each one uses. Both sides of a topic take its QoS from here:
// DDS only matches a reader with a writer whose offer satisfies it (a reliable reader never matches a
// best-effort writer).
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "drivers/dds/dds.hpp"

namespace grconv::topics {

// ROS 2 maps topic /a/b to DDS topic rt/a/b.
inline constexpr const char* kGrasps = "rt/grconv/grasps";
inline constexpr const char* kStatus = "rt/grconv/status";
inline constexpr const char* kLeftJointCommand = "rt/robot/limb/left/joint_command";
inline constexpr const char* kRightJointCommand = "rt/robot/limb/right/joint_command";
inline constexpr const char* kJointStates = "rt/robot/joint_states";
inline constexpr const char* kLeftGripperCommand = "rt/robot/end_effector/left_gripper/command";
inline constexpr const char* kLeftGripperState = "rt/robot/end_effector/left_gripper/state";
inline constexpr const char* kRightGripperCommand = "rt/robot/end_effector/right_gripper/command";
inline constexpr const char* kRightGripperState = "rt/robot/end_effector/right_gripper/state";

// Grasps: reliable, keep-last 1 (a controller wants the newest), transient-local so a subscriber that
// starts or restarts while the edge node runs gets the newest array at once.
inline constexpr dds::QosSpec kGraspsQos{dds::Reliability::reliable, dds::Durability::transient_local, 1};
// Status: best-effort; the next one follows within a second.
inline constexpr dds::QosSpec kStatusQos{dds::Reliability::best_effort, dds::Durability::volatile_, 1};
// Commands: reliable, newest wins (a stale set-point is worse than none).
inline constexpr dds::QosSpec kCommandQos{dds::Reliability::reliable, dds::Durability::volatile_, 1};
// Robot state (joints, gripper): reliable keep-last 1, as ROS 2's default reader expects.
inline constexpr dds::QosSpec kStateQos{dds::Reliability::reliable, dds::Durability::volatile_, 1};

enum class MessageType { grasp_array, edge_status, joint_command, joint_state, gripper_command, gripper_state };

struct TopicInfo {
  const char* name;
  MessageType type;
  dds::QosSpec qos;
};

// Every topic of ours, for tools such as grconv-echo.
std::span<const TopicInfo> known_topics();
// Accepts "rt/grconv/grasps", "/grconv/grasps" or "grconv/grasps"; nullptr when unknown.
const TopicInfo* find_topic(std::string_view name);

// Several cameras and arms on one domain: each node's topics live under a ROS 2 node namespace, as
// `ros2 run ... --ros-args -r __ns:=/cam1` gives, so /grconv/grasps becomes /cam1/grconv/grasps (DDS
// rt/cam1/grconv/grasps). The message types stay keyless, so a ROS 2 reader of grconv_msgs still matches.
// A namespace is checked as ROS 2 checks one: tokens of [A-Za-z0-9_] not starting with a digit, separated by
// single '/'; a leading '/' is optional. Returns it without leading or trailing '/' ("" and "/" = none);
// throws grconv::Error naming the rule it breaks.
std::string normalize_namespace(std::string_view ns);
// `topic` ("rt/grconv/grasps") under `ns`: "rt/<ns>/grconv/grasps"; the topic itself for no namespace.
std::string in_namespace(std::string_view ns, std::string_view topic);

// A topic of ours by its full name, possibly under a namespace ("/cam1/grconv/grasps"): its DDS name and the
// type and QoS of the topic it is an instance of. Empty when it names no topic of ours.
struct NamedTopic {
  std::string dds_name;
  const TopicInfo* info;
};
std::optional<NamedTopic> resolve_topic(std::string_view name);

}  // namespace grconv::topics
