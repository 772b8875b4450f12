// Every field of every message survives encode -> idlc C struct -> decode, compared as JSON. The build keeps
// to_json complete (drivers/dds/field_count.hpp), and each sample below is checked to set every JSON field
// away from its default, so a field that encode or decode drops, or converts into a neighbour, shows here.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "drivers/dds/json.hpp"
#include "drivers/dds/messages.hpp"

namespace grconv::testing {
namespace {

using nlohmann::json;

msg::Header header(int k) { return {{1'700'000'000 + k, 100'000u + uint32_t(k)}, "frame_" + std::to_string(k)}; }

msg::StageLatency latency(float k) { return {k + 0.1f, k + 0.2f, k + 0.3f, k + 0.4f, k + 0.5f, k + 0.6f}; }

msg::Grasp grasp(float k) { return {k + 1, k + 2, 0.25f, k + 4, k + 5, 0.5f, 0.01f, -0.02f, 0.7f, 0.05f, true}; }

msg::GraspArray grasp_array() {
  msg::GraspArray m;
  m.header = header(1);
  m.frame_number = 11;
  m.camera_id = "cam1";
  m.source_frame = "pcd0190";
  m.image_width = 641;
  m.image_height = 481;
  m.roi_x = 208;
  m.roi_y = 128;
  m.roi_width = 224;
  m.roi_height = 225;
  m.latency = latency(1);
  m.grasps = {grasp(10), grasp(20)};
  m.grasps[1].depth_valid = false;
  return m;
}

msg::EdgeStatus edge_status() {
  msg::EdgeStatus m;
  m.header = header(2);
  m.camera_id = "cam2";
  m.source = "replay:/data/cornell";
  m.state = "running";
  m.message = "a warning";
  m.model_hash = "deadbeef";
  m.model = "int8 avx512vnni x2";
  m.isa = "avx512vnni";
  m.threads = 2;
  m.camera_rate_hz = 30;
  m.publish_rate_hz = 29;
  m.frames_captured = 1001;
  m.frames_published = 1002;
  m.frames_dropped = 1003;
  m.frames_corrupt = 1004;
  m.frames_failed = 1005;
  m.window_frames = 1006;
  m.p50 = latency(50);
  m.p90 = latency(90);
  m.p99 = latency(99);
  m.max = latency(200);
  m.uptime_s = 12.5;
  return m;
}

msg::JointCommand joint_command() {
  msg::JointCommand m;
  m.mode = msg::JointCommand::torque;
  m.command = {0.5, -0.75};
  m.names = {"left_s0", "left_s1"};
  return m;
}

msg::JointState joint_state() {
  msg::JointState m;
  m.header = header(3);
  m.name = {"left_s0", "left_s1"};
  m.position = {0.1, 0.2};
  m.velocity = {0.3, 0.4};
  m.effort = {0.5, 0.6};
  return m;
}

msg::GripperCommand gripper_command() {
  msg::GripperCommand m;
  m.header = header(4);
  m.gripper = "left_gripper";
  m.command = msg::GripperCommand::calibrate;
  m.position = 12.5;
  m.force = 33;
  m.command_id = 7;
  return m;
}

msg::GripperState gripper_state() {
  msg::GripperState m;
  m.header = header(5);
  m.gripper = "right_gripper";
  m.enabled = m.calibrated = m.ready = m.moving = m.gripping = m.missed = m.error = true;
  m.position = 44;
  m.force = 55;
  m.command_id = 9;
  return m;
}

// The JSON fields (by path) that `sample` leaves at their value in `defaults`.
std::string fields_left_at_default(const json& sample, const json& defaults) {
  const json flat = sample.flatten(), flat_defaults = defaults.flatten();
  std::string left;
  for (const auto& [path, value] : flat_defaults.items())
    if (flat.contains(path) && flat[path] == value) left += path + " ";
  return left;
}

template <class Msg>
void expect_every_field_round_trips(const Msg& in) {
  EXPECT_EQ(fields_left_at_default(json(in), json(Msg{})), "") << "the sample leaves these fields at their default";
  using T = msg::Traits<Msg>;
  typename T::CType c{};
  typename T::Scratch scratch;
  T::encode(in, c, scratch);
  Msg out;
  T::decode(c, out);
  EXPECT_EQ(json::diff(json(in), json(out)).dump(), "[]") << "what decode(encode(sample)) changed";
}

TEST(MessageFields, EveryFieldOfEveryMessageSurvivesTheCStruct) {
  EXPECT_EQ(fields_left_at_default(json(grasp(10)), json(msg::Grasp{})), "");  // the grasps, which default empty
  expect_every_field_round_trips(grasp_array());
  expect_every_field_round_trips(edge_status());
  expect_every_field_round_trips(joint_command());
  expect_every_field_round_trips(joint_state());
  expect_every_field_round_trips(gripper_command());
  expect_every_field_round_trips(gripper_state());
}

}  // namespace
}  // namespace grconv::testing
