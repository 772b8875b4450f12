// The C++ messages survive the trip through the generated C types and through Cyclone (in one process),
// with the QoS each topic promises: grasps keep the newest sample for late joiners, status is best-effort.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "drivers/dds/json.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"
#include "common/allocation_count.hpp"
#include "edge_test_support.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

msg::GraspArray sample_grasps(uint64_t frame) {
  msg::GraspArray m;
  m.header.stamp = msg::Time::from_ns(1'700'000'000'123'456'789);
  m.header.frame_id = "camera_color_optical_frame";
  m.frame_number = frame;
  m.camera_id = "cam0";
  m.source_frame = "pcd0190";
  m.image_width = 640;
  m.image_height = 480;
  m.roi_x = 208;
  m.roi_y = 128;
  m.roi_width = m.roi_height = 224;
  m.latency = {1, 2, 3, 4, 5, 15};
  m.grasps.push_back({300.f, 200.f, 0.5f, 40.f, 20.f, 0.9f, 0.01f, -0.02f, 0.7f, 0.05f, true});
  m.grasps.push_back({310.f, 210.f, -1.f, 30.f, 15.f, 0.4f, NAN, NAN, NAN, NAN, false});
  return m;
}

void expect_equal(const msg::GraspArray& a, const msg::GraspArray& b) {
  EXPECT_EQ(a.header.stamp.to_ns(), b.header.stamp.to_ns());
  EXPECT_EQ(a.header.frame_id, b.header.frame_id);
  EXPECT_EQ(a.frame_number, b.frame_number);
  EXPECT_EQ(a.camera_id, b.camera_id);
  EXPECT_EQ(a.source_frame, b.source_frame);
  EXPECT_EQ(a.roi_x, b.roi_x);
  EXPECT_EQ(a.roi_height, b.roi_height);
  EXPECT_EQ(a.latency.total_ms, b.latency.total_ms);
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (size_t i = 0; i < a.grasps.size(); ++i) {
    EXPECT_EQ(a.grasps[i].u, b.grasps[i].u);
    EXPECT_EQ(a.grasps[i].angle, b.grasps[i].angle);
    EXPECT_EQ(a.grasps[i].depth_valid, b.grasps[i].depth_valid);
    if (a.grasps[i].depth_valid) {
      EXPECT_EQ(a.grasps[i].z, b.grasps[i].z);
    } else {
      EXPECT_TRUE(std::isnan(b.grasps[i].z));
    }
  }
}

TEST(DdsMessages, TimeSplitsNanoseconds) {
  EXPECT_EQ(msg::Time::from_ns(1'500'000'001).sec, 1);
  EXPECT_EQ(msg::Time::from_ns(1'500'000'001).nanosec, 500'000'001u);
  EXPECT_EQ(msg::Time::from_ns(-1).sec, -1);
  EXPECT_EQ(msg::Time::from_ns(-1).nanosec, 999'999'999u);
  EXPECT_EQ(msg::Time::from_ns(-1).to_ns(), -1);
}

TEST(DdsMessages, EncodeDecodeWithoutDds) {
  using T = msg::Traits<msg::GraspArray>;
  const msg::GraspArray in = sample_grasps(7);
  T::CType c{};
  T::Scratch scratch;
  T::encode(in, c, scratch);
  msg::GraspArray out;
  T::decode(c, out);
  expect_equal(in, out);

  msg::JointState js;
  js.header.stamp = {1, 2};
  js.header.frame_id = "base";
  js.name = {"left_s0", "left_s1"};
  js.position = {0.1, 0.2};
  js.velocity = {0, 0};
  using J = msg::Traits<msg::JointState>;
  J::CType jc{};
  J::Scratch js_scratch;
  J::encode(js, jc, js_scratch);
  msg::JointState js_out;
  J::decode(jc, js_out);
  EXPECT_EQ(js_out.name, js.name);
  EXPECT_EQ(js_out.position, js.position);
  EXPECT_TRUE(js_out.effort.empty());
}

TEST(DdsMessages, EveryTypeRoundTripsThroughCyclone) {
  dds_env();
  dds::Participant p;
  {
    dds::Writer<msg::GraspArray> w(p, topics::kGrasps, topics::kGraspsQos);
    dds::Reader<msg::GraspArray> r(p, topics::kGrasps, topics::kGraspsQos);
    ASSERT_TRUE(w.wait_for_readers(1, 5000ms));
    w.write(sample_grasps(3));
    msg::GraspArray got;
    dds::SampleInfo info;
    ASSERT_TRUE(r.take(got, 5s, &info));
    expect_equal(sample_grasps(3), got);
    EXPECT_GT(info.source_timestamp_ns, 0);
  }
  {
    msg::JointCommand cmd;
    cmd.mode = msg::JointCommand::position;
    cmd.names = {"left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"};
    cmd.command = {0, -0.55, 0, 0.75, 0, 1.26, 0};
    dds::Writer<msg::JointCommand> w(p, topics::kLeftJointCommand, topics::kCommandQos);
    dds::Reader<msg::JointCommand> r(p, topics::kLeftJointCommand, topics::kCommandQos);
    ASSERT_TRUE(w.wait_for_readers(1, 5000ms));
    w.write(cmd);
    msg::JointCommand got;
    ASSERT_TRUE(r.take(got, 5s));
    EXPECT_EQ(got.mode, 1);
    EXPECT_EQ(got.names, cmd.names);
    EXPECT_EQ(got.command, cmd.command);
  }
  {
    msg::JointState js;
    js.header.stamp = {5, 6};
    js.name = {"left_s0"};
    js.position = {0.25};
    js.velocity = {0.5};
    js.effort = {1.5};
    dds::Writer<msg::JointState> w(p, topics::kJointStates, topics::kStateQos);
    dds::Reader<msg::JointState> r(p, topics::kJointStates, topics::kStateQos);
    ASSERT_TRUE(w.wait_for_readers(1, 5000ms));
    w.write(js);
    msg::JointState got;
    ASSERT_TRUE(r.take(got, 5s));
    EXPECT_EQ(got.header.stamp.sec, 5);
    EXPECT_EQ(got.velocity, js.velocity);
    EXPECT_EQ(got.effort, js.effort);
  }
  {
    msg::GripperCommand gc;
    gc.gripper = "left_gripper";
    gc.command = msg::GripperCommand::go;
    gc.position = 0;
    gc.command_id = 42;
    dds::Writer<msg::GripperCommand> w(p, topics::kLeftGripperCommand, topics::kCommandQos);
    dds::Reader<msg::GripperCommand> r(p, topics::kLeftGripperCommand, topics::kCommandQos);
    ASSERT_TRUE(w.wait_for_readers(1, 5000ms));
    w.write(gc);
    msg::GripperCommand got;
    ASSERT_TRUE(r.take(got, 5s));
    EXPECT_EQ(got.gripper, "left_gripper");
    EXPECT_EQ(got.command_id, 42u);
    EXPECT_EQ(got.position, 0);
  }
  {
    msg::GripperState gs;
    gs.gripper = "left_gripper";
    gs.gripping = true;
    gs.position = 37.5;
    dds::Writer<msg::GripperState> w(p, topics::kLeftGripperState, topics::kStateQos);
    dds::Reader<msg::GripperState> r(p, topics::kLeftGripperState, topics::kStateQos);
    ASSERT_TRUE(w.wait_for_readers(1, 5000ms));
    w.write(gs);
    msg::GripperState got;
    ASSERT_TRUE(r.take(got, 5s));
    EXPECT_TRUE(got.gripping);
    EXPECT_FALSE(got.missed);
    EXPECT_EQ(got.position, 37.5);
  }
  {
    msg::EdgeStatus st;
    st.state = "running";
    st.model_hash = "deadbeef";
    st.frames_corrupt = 3;
    st.p99.total_ms = 42;
    dds::Writer<msg::EdgeStatus> w(p, topics::kStatus, topics::kStatusQos);
    dds::Reader<msg::EdgeStatus> r(p, topics::kStatus, topics::kStatusQos);
    ASSERT_TRUE(w.wait_for_readers(1, 5000ms));
    w.write(st);
    msg::EdgeStatus got;
    ASSERT_TRUE(r.take(got, 5s));
    EXPECT_EQ(got.state, "running");
    EXPECT_EQ(got.model_hash, "deadbeef");
    EXPECT_EQ(got.frames_corrupt, 3u);
    EXPECT_EQ(got.p99.total_ms, 42.f);
  }
}

TEST(DdsMessages, LateGraspSubscriberGetsTheNewestArrayOnly) {
  dds_env();
  dds::Participant p;
  dds::Writer<msg::GraspArray> w(p, topics::kGrasps, topics::kGraspsQos);
  for (uint64_t f = 0; f < 5; ++f) w.write(sample_grasps(f));
  dds::Reader<msg::GraspArray> late(p, topics::kGrasps, topics::kGraspsQos);  // joins after the writes
  msg::GraspArray got;
  ASSERT_TRUE(late.take(got, 5s));
  EXPECT_EQ(got.frame_number, 4u) << "keep-last 1, transient-local: the newest array, at once";
  EXPECT_FALSE(late.take(got, 200ms)) << "and nothing older";
}

TEST(DdsMessages, TakeTimesOutWithoutWriters) {
  dds_env();
  dds::Participant p;
  dds::Reader<msg::EdgeStatus> r(p, topics::kStatus, topics::kStatusQos);
  msg::EdgeStatus got;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(r.take(got, 150ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 140ms);
  EXPECT_EQ(r.matched_writers(), 0u);
}

TEST(DdsMessages, SteadyPublishingAndTakingAllocateNothing) {
  // What the controller does every period (takes grasps, joint states and the gripper state, checks them, sends
  // a gripper command) and the edge node every frame (writes grasps): no allocation once the buffers are sized,
  // whether a take finds a sample or not.
  dds_env();
  dds::Participant p;
  dds::Writer<msg::GraspArray> grasp_writer(p, topics::kGrasps, topics::kGraspsQos);
  dds::Reader<msg::GraspArray> grasp_reader(p, topics::kGrasps, topics::kGraspsQos);
  dds::Writer<msg::JointState> joint_writer(p, topics::kJointStates, topics::kStateQos);
  dds::Reader<msg::JointState> joint_reader(p, topics::kJointStates, topics::kStateQos);
  dds::Writer<msg::GripperState> gripper_writer(p, topics::kLeftGripperState, topics::kStateQos);
  dds::Reader<msg::GripperState> gripper_reader(p, topics::kLeftGripperState, topics::kStateQos);
  dds::Writer<msg::GripperCommand> command_writer(p, topics::kLeftGripperCommand, topics::kCommandQos);
  ASSERT_TRUE(grasp_writer.wait_for_readers(1, 5000ms));
  ASSERT_TRUE(joint_writer.wait_for_readers(1, 5000ms));
  ASSERT_TRUE(gripper_writer.wait_for_readers(1, 5000ms));
  const msg::GraspArray grasps = sample_grasps(1);
  msg::JointState joints;
  joints.name = {"left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"};
  joints.position.assign(joints.name.size(), 0.5);
  msg::GripperState gripper;
  gripper.gripper = "left_gripper";
  gripper.position = 50;
  msg::GripperCommand command;
  command.gripper = "left_gripper";
  msg::GraspArray grasps_in;
  msg::JointState joints_in;
  msg::GripperState gripper_in;
  dds::SampleInfo info;
  std::string why;
  long takes = 0, empty_takes = 0;
  const auto period = [&] {
    grasp_writer.write(grasps);
    joint_writer.write(joints);
    gripper_writer.write(gripper);
    // Local delivery: the samples are in the readers' caches when write returns.
    takes += grasp_reader.try_take(grasps_in, &info) && msg::valid(grasps_in, &why);
    takes += joint_reader.try_take(joints_in, &info) && msg::valid(joints_in, &why);
    takes += gripper_reader.try_take(gripper_in, &info) && msg::valid(gripper_in, &why);
    empty_takes += !grasp_reader.try_take(grasps_in, &info);
    empty_takes += !joint_reader.try_take(joints_in, &info);
    empty_takes += !gripper_reader.try_take(gripper_in, &info);
    command_writer.write(command);
  };
  for (int warm = 0; warm < 3; ++warm) period();
  ASSERT_EQ(takes, 9) << why;
  const long before = allocation_count();
  for (int i = 0; i < 200; ++i) period();
  EXPECT_EQ(allocation_count() - before, 0) << "operator new calls in 200 periods";
  EXPECT_EQ(takes, 9 + 600) << "every take found its sample, and every sample was valid";
  EXPECT_EQ(empty_takes, 3 * 203) << "and the takes after them found none";
  expect_equal(grasps, grasps_in);
}

TEST(DdsTopics, NamesAndQos) {
  EXPECT_STREQ(topics::kGrasps, "rt/grconv/grasps");
  EXPECT_STREQ(topics::kStatus, "rt/grconv/status");
  EXPECT_STREQ(topics::kLeftJointCommand, "rt/robot/limb/left/joint_command");
  EXPECT_STREQ(topics::kJointStates, "rt/robot/joint_states");
  ASSERT_NE(topics::find_topic("/grconv/grasps"), nullptr);
  EXPECT_EQ(topics::find_topic("grconv/grasps"), topics::find_topic("rt/grconv/grasps"));
  EXPECT_EQ(topics::find_topic("rt/grconv/nothing"), nullptr);
  EXPECT_EQ(topics::kGraspsQos.reliability, dds::Reliability::reliable);
  EXPECT_EQ(topics::kGraspsQos.depth, 1);
  EXPECT_EQ(topics::kStatusQos.reliability, dds::Reliability::best_effort);
  EXPECT_EQ(topics::kCommandQos.reliability, dds::Reliability::reliable);
  // Type names follow ROS 2's mapping, so a ROS 2 node with the same .msg files matches them.
  EXPECT_STREQ(msg::Traits<msg::GraspArray>::descriptor()->m_typename, "grconv_msgs::msg::dds_::GraspArray_");
  EXPECT_STREQ(msg::Traits<msg::JointCommand>::descriptor()->m_typename, "grconv_msgs::msg::dds_::JointCommand_");
  EXPECT_STREQ(msg::Traits<msg::JointState>::descriptor()->m_typename, "grconv_msgs::msg::dds_::JointState_");
}

TEST(DdsJson, GraspArrayFieldsAndNaN) {
  const nlohmann::json j = sample_grasps(9);
  EXPECT_EQ(j["frame_number"], 9);
  EXPECT_EQ(j["header"]["frame_id"], "camera_color_optical_frame");
  EXPECT_EQ(j["grasps"].size(), 2u);
  // NaN has no JSON spelling: it is written as null.
  EXPECT_EQ(nlohmann::json::parse(j.dump())["grasps"][1]["z"], nullptr);
  EXPECT_EQ(j["grasps"][1]["depth_valid"], false);
  EXPECT_FLOAT_EQ(j["latency"]["total_ms"].get<float>(), 15.f);
}

}  // namespace
}  // namespace grconv::testing
