// The IDL's bounds and the receivers' field checks: our writers refuse data longer than the IDL allows, with
// the field's name; a peer without those bounds (tests/edge/idl/unbounded_peer.idl) gets its over-long samples
// dropped by our readers, and its NaN samples refused by msg::valid with a reason.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "drivers/dds/messages.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"
#include "edge_test_support.hpp"
#include "model/base/error.hpp"
#include "unbounded_peer.h"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

msg::GraspArray small_array() {
  msg::GraspArray m;
  m.header.frame_id = "camera_color_optical_frame";
  m.camera_id = "cam0";
  m.grasps.push_back({300.f, 200.f, 0.5f, 40.f, 20.f, 0.9f, 0.01f, -0.02f, 0.7f, 0.05f, true});
  return m;
}

template <class Msg>
std::string encode_error(const Msg& m) {
  typename msg::Traits<Msg>::CType c{};
  typename msg::Traits<Msg>::Scratch scratch;
  try {
    msg::Traits<Msg>::encode(m, c, scratch);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(DdsBounds, WritersRefuseDataLongerThanTheIdlAllows) {
  msg::GraspArray a = small_array();
  a.grasps.assign(msg::kMaxGrasps, a.grasps[0]);
  a.camera_id.assign(grconv_msgs_msg_GraspArray_Constants_MAX_CAMERA_ID, 'c');
  a.header.frame_id.assign(msg::kMaxFrameId, 'f');
  EXPECT_EQ(encode_error(a), "") << "at the bounds";
  a.grasps.push_back(a.grasps[0]);
  EXPECT_EQ(encode_error(a), "GraspArray.grasps: 65 grasps, more than its bound of 64 (drivers/dds/idl)");
  a.grasps.pop_back();
  a.camera_id += 'c';
  EXPECT_EQ(encode_error(a), "GraspArray.camera_id: 65 bytes, more than its bound of 64 (drivers/dds/idl)");
  a.camera_id = std::string("ca\0m", 4);
  EXPECT_EQ(encode_error(a), "GraspArray.camera_id: contains a NUL byte (a DDS string ends at its first NUL)");
  a.camera_id = "cam0";
  a.header.frame_id += 'f';
  EXPECT_NE(encode_error(a).find("GraspArray.header.frame_id: 129 bytes"), std::string::npos);

  msg::JointState js;
  js.name.assign(msg::kMaxStateJoints + 1, "j");
  js.position.assign(js.name.size(), 0.0);
  EXPECT_EQ(encode_error(js), "JointState.name: 65 names, more than its bound of 64 (drivers/dds/idl)");
  js.name = {std::string(msg::kMaxJointName + 1, 'n')};
  js.position = {0.0};
  EXPECT_EQ(encode_error(js), "JointState.name: 65 bytes, more than its bound of 64 (drivers/dds/idl)");
  js.name = {"left_s0"};
  js.effort.assign(msg::kMaxStateJoints + 1, 0.0);
  EXPECT_EQ(encode_error(js), "JointState.effort: 65 elements, more than its bound of 64 (drivers/dds/idl)");

  msg::JointCommand jc;
  jc.names.assign(msg::kMaxCommandJoints + 1, "j");
  jc.command.assign(jc.names.size(), 0.0);
  EXPECT_NE(encode_error(jc).find("JointCommand.command: 33 elements"), std::string::npos);
  msg::GripperCommand gc;
  gc.gripper.assign(msg::kMaxGripperName + 1, 'g');
  EXPECT_NE(encode_error(gc).find("GripperCommand.gripper: 33 bytes"), std::string::npos);

  // Through a real writer the same error reaches the caller, and nothing is sent.
  dds_env();
  dds::Participant p;
  dds::Writer<msg::GraspArray> w(p, "rt/test/bounds_refused", topics::kGraspsQos);
  a.header.frame_id = "camera";
  a.grasps.resize(msg::kMaxGrasps + 1);
  EXPECT_THROW(w.write(a), Error);
}

TEST(DdsBounds, EdgeStatusMessageIsCutToItsBound) {
  // The edge node's free-text message is cut rather than refused (EdgeNode::publish_status); the writer
  // itself refuses it one byte over.
  msg::EdgeStatus st;
  st.state = "running";
  st.message.assign(msg::kMaxStatusMessage, 'm');
  EXPECT_EQ(encode_error(st), "");
  st.message += 'm';
  EXPECT_NE(encode_error(st).find("EdgeStatus.message: 1025 bytes"), std::string::npos);
}

TEST(DdsReceived, ValidRefusesWhatReceiversCannotUseAndSaysWhy) {
  std::string why;
  msg::GraspArray a = small_array();
  a.grasps.push_back({310.f, 210.f, -1.f, 30.f, 15.f, 0.4f, NAN, NAN, NAN, NAN, false});
  EXPECT_TRUE(msg::valid(a, &why)) << why << " (no depth: x, y, z may be NaN)";
  EXPECT_EQ(why, "");
  const auto refused = [&](auto m) {
    why.clear();
    return !msg::valid(m, &why) ? why : std::string("accepted");
  };
  msg::GraspArray bad = a;
  bad.grasps[0].z = NAN;
  EXPECT_EQ(refused(bad), "grasp.z is not finite (nan)");
  bad = a;
  bad.grasps[0].z = -0.5f;
  EXPECT_EQ(refused(bad), "grasp.z is not in front of the camera (-0.5)");
  bad = a;
  bad.grasps[1].quality = NAN;
  EXPECT_EQ(refused(bad), "grasp.quality is not finite (nan)");
  bad = a;
  bad.grasps[1].angle = 2.0f;
  EXPECT_EQ(refused(bad), "grasp.angle is outside [-1.5708, 1.5708] (2)");
  bad = a;
  bad.header.stamp.nanosec = 1'000'000'000u;
  EXPECT_EQ(refused(bad), "header.stamp.nanosec is not below 1e9 (1e+09)");
  bad = a;
  bad.latency.total_ms = INFINITY;
  EXPECT_EQ(refused(bad), "latency has a non-finite stage time (inf)");

  msg::JointState js;
  js.name = {"left_s0", "left_s1"};
  js.position = {0.1, 0.2};
  EXPECT_EQ(refused(js), "accepted");
  js.velocity = {0.0};
  EXPECT_EQ(refused(js), "velocity has neither one value per name nor none (1)");
  js.velocity = {};
  js.position[1] = NAN;
  EXPECT_EQ(refused(js), "position has a non-finite value (nan)");
  js.position[1] = 0.2;
  js.name[1] = "left_s0";
  EXPECT_EQ(refused(js), "name names 'left_s0' twice");
  js.name[1] = "";
  EXPECT_EQ(refused(js), "name[1] is empty");

  msg::GripperState gs;
  gs.position = 100;
  EXPECT_EQ(refused(gs), "accepted");
  gs.position = NAN;
  EXPECT_EQ(refused(gs), "position is not finite (nan)");
  gs.position = 101;
  EXPECT_EQ(refused(gs), "position is outside [0, 100] (101)");

  msg::JointCommand jc;
  jc.names = {"left_s0"};
  jc.command = {0.0, 1.0};
  EXPECT_EQ(refused(jc), "command does not have one value per name (2)");
  jc.command = {INFINITY};
  EXPECT_EQ(refused(jc), "command has a non-finite value (inf)");
  jc.command = {0.0};
  jc.mode = 9;
  EXPECT_EQ(refused(jc), "mode is not a JointCommand mode (9)");

  msg::GripperCommand gc;
  gc.force = NAN;
  EXPECT_EQ(refused(gc), "force is not finite (nan)");
  gc.force = 50;
  gc.command = 0;
  EXPECT_EQ(refused(gc), "command is not a GripperCommand command (0)");

  msg::EdgeStatus st;
  st.state = "running";
  EXPECT_EQ(refused(st), "accepted");
  st.state = "exploded";
  EXPECT_EQ(refused(st), "state 'exploded' is not an EdgeStatus state");
}

// The peer's type under our type name and without type information, so our readers match it by name (as
// they match a ROS 2 node's, which carries none).
dds_topic_descriptor_t as_ours(const dds_topic_descriptor_t& peer, const char* our_type) {
  return {peer.m_size,  peer.m_align, peer.m_flagset & ~uint32_t(DDS_TOPIC_XTYPES_METADATA),
          peer.m_nkeys, our_type,     peer.m_keys,
          peer.m_nops,  peer.m_ops,   peer.m_meta,
          {},           {},           peer.restrict_data_representation};
}

struct PeerWriter {
  PeerWriter(const dds::Participant& p, const dds_topic_descriptor_t* d, const std::string& topic) {
    topic_ = dds::Entity(dds::check(dds_create_topic(p.get(), d, topic.c_str(), nullptr, nullptr), "peer topic"));
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    writer_ = dds::Entity(dds::check(dds_create_writer(p.get(), topic_.get(), qos, nullptr), "peer writer"));
    dds_delete_qos(qos);
  }
  bool matched(std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      dds_publication_matched_status_t s{};
      dds_get_publication_matched_status(writer_.get(), &s);
      if (s.current_count > 0) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
  }
  void write(const void* sample) { dds::check(dds_write(writer_.get(), sample), "peer write"); }
  dds::Entity topic_, writer_;
};

TEST(DdsBounds, OverlongSamplesFromAPeerAreDroppedAndNaNSamplesRefused) {
  dds_env();
  dds::Participant ours, theirs;
  const dds::QosSpec qos{dds::Reliability::reliable, dds::Durability::volatile_, 16};
  dds::Reader<msg::GraspArray> grasps(ours, "rt/test/peer_grasps", qos);
  dds::Reader<msg::JointState> joints(ours, "rt/test/peer_joints", qos);
  const dds_topic_descriptor_t grasp_type = as_ours(grconv_peer_msg_dds__GraspArray__desc,
                                                    msg::Traits<msg::GraspArray>::descriptor()->m_typename);
  const dds_topic_descriptor_t joint_type = as_ours(grconv_peer_msg_dds__JointState__desc,
                                                    msg::Traits<msg::JointState>::descriptor()->m_typename);
  PeerWriter grasp_peer(theirs, &grasp_type, "rt/test/peer_grasps");
  PeerWriter joint_peer(theirs, &joint_type, "rt/test/peer_joints");
  ASSERT_TRUE(grasp_peer.matched(5000ms)) << "the peer's type did not match ours by name";
  ASSERT_TRUE(joint_peer.matched(5000ms));

  // Grasps: 65 (one over), a 65-byte camera id, then a good one, which alone arrives.
  std::vector<grconv_peer_msg_dds__Grasp_> buffer(msg::kMaxGrasps + 1,
                                                  {300, 200, 0.5f, 40, 20, 0.9f, 0.01f, -0.02f, 0.7f, 0.05f, true});
  std::string camera(65, 'c'), frame = "camera", empty;
  grconv_peer_msg_dds__GraspArray_ g{};
  g.header.frame_id = frame.data();
  g.camera_id = camera.data();
  g.source_frame = empty.data();
  g.grasps._buffer = buffer.data();
  g.grasps._length = g.grasps._maximum = uint32_t(buffer.size());
  g.frame_number = 1;
  grasp_peer.write(&g);
  g.grasps._length = 1;
  g.frame_number = 2;
  grasp_peer.write(&g);
  camera.assign(64, 'c');  // at the bound
  g.camera_id = camera.data();
  g.frame_number = 3;
  grasp_peer.write(&g);
  msg::GraspArray got;
  ASSERT_TRUE(grasps.take(got, 5s));
  EXPECT_EQ(got.frame_number, 3u) << "frames 1 (65 grasps) and 2 (65-byte camera id) must never arrive";
  EXPECT_EQ(got.camera_id.size(), 64u);
  std::string why;
  EXPECT_TRUE(msg::valid(got, &why)) << why;
  EXPECT_FALSE(grasps.take(got, 300ms)) << "frame " << got.frame_number;

  // Joint states: one CDR-valid but NaN (arrives, refused by valid), one with 65 names (dropped).
  std::vector<std::string> names = {"left_s0", "left_s1"};
  std::vector<char*> name_ptrs = {names[0].data(), names[1].data()};
  std::vector<double> position = {0.1, NAN};
  grconv_peer_msg_dds__JointState_ js{};
  js.header.frame_id = empty.data();
  js.header.stamp.sec = 7;
  js.name._buffer = name_ptrs.data();
  js.name._length = js.name._maximum = 2;
  js.position._buffer = position.data();
  js.position._length = js.position._maximum = 2;
  joint_peer.write(&js);
  std::vector<char*> many(msg::kMaxStateJoints + 1, names[0].data());
  std::vector<double> zeros(many.size(), 0.0);
  js.name._buffer = many.data();
  js.name._length = js.name._maximum = uint32_t(many.size());
  js.position._buffer = zeros.data();
  js.position._length = js.position._maximum = uint32_t(zeros.size());
  js.header.stamp.sec = 8;
  joint_peer.write(&js);
  msg::JointState state;
  ASSERT_TRUE(joints.take(state, 5s));
  EXPECT_EQ(state.header.stamp.sec, 7);
  EXPECT_FALSE(msg::valid(state, &why));
  EXPECT_EQ(why, "position has a non-finite value (nan)");
  EXPECT_FALSE(joints.take(state, 300ms))
      << "the 65-name state must never arrive (stamp " << state.header.stamp.sec << ")";
}

}  // namespace
}  // namespace grconv::testing
