// The controller's TF and target publication over real Cyclone DDS: rt/tf_static carries base → the camera's
// optical frame equal to the hand-eye transform (within 1e-9) with tf2_ros's static QoS, so a reader that joins
// later still gets it; a grasp array naming another frame republishes under that name, a malformed one is
// ignored; the selected grasp goes out on rt/grconv/target as a PoseStamped in the base frame.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "common/eventually.hpp"
#include "common/loopback_dds.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "grconv-controller/frame_publisher.hpp"
#include "model/base/error.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

struct TfSample {
  tf2_msgs_msg_dds__TFMessage_ m{};
  ~TfSample() { dds_sample_free(&m, &tf2_msgs_msg_dds__TFMessage__desc, DDS_FREE_CONTENTS); }
};
struct PoseSample {
  geometry_msgs_msg_dds__PoseStamped_ m{};
  ~PoseSample() { dds_sample_free(&m, &geometry_msgs_msg_dds__PoseStamped__desc, DDS_FREE_CONTENTS); }
};

Eigen::Isometry3d hand_eye() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.2, -0.9, 0.3).normalized())).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.61, -0.12, 0.93);
  return t;
}

Eigen::Isometry3d as_isometry(const geometry_msgs_msg_dds__Vector3_& p, const geometry_msgs_msg_dds__Quaternion_& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x, p.y, p.z);
  return t;
}

void expect_near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tol) << a.matrix() << "\n vs \n" << b.matrix();
}

controller::FramePublisherOptions frames(const char* base, const char* camera, const char* target_topic) {
  controller::FramePublisherOptions o;
  o.base_frame = base;
  o.camera_frame = camera;
  o.target_topic = target_topic;
  return o;
}

class FramePublisherTest : public ::testing::Test {
 protected:
  // Leased first (members are built before SetUp): the participant must be in this process's own domain.
  DdsTestEnvironment& env = dds_env();
  dds::Participant participant;

  // A reader started after the publisher: transient local delivers the transform all the same.
  bool take_tf(TfSample& s) {
    dds::RawReader reader(participant, &tf2_msgs_msg_dds__TFMessage__desc, topics::kTfStatic, topics::kTfStaticQos);
    return eventually([&] { return reader.take_into(&s.m); }, 5000ms);
  }
};

TEST_F(FramePublisherTest, StaticTransformIsTheHandEyeAndReachesALateReader) {
  controller::FramePublisher pub(participant, hand_eye(), {});
  TfSample s;
  ASSERT_TRUE(take_tf(s));
  ASSERT_EQ(s.m.transforms._length, 1u);
  const auto& t = s.m.transforms._buffer[0];
  EXPECT_STREQ(t.header.frame_id, "base");
  EXPECT_STREQ(t.child_frame_id, "camera_color_optical_frame");
  EXPECT_GT(t.header.stamp.sec, 1'600'000'000) << "stamped with the wall clock";
  geometry_msgs_msg_dds__Vector3_ p = t.transform.translation;
  expect_near(as_isometry(p, t.transform.rotation), hand_eye(), 1e-9);
  EXPECT_EQ(pub.transforms_published(), 1u);
}

TEST_F(FramePublisherTest, AnotherCameraFrameRepublishesAMalformedOneIsIgnored) {
  controller::FramePublisher pub(participant, hand_eye(), frames("world_base", "cam0_optical", ""));
  EXPECT_TRUE(pub.use_camera_frame("cam0_optical", dds::wall_time_ns()));
  EXPECT_TRUE(pub.use_camera_frame("", dds::wall_time_ns()));
  EXPECT_EQ(pub.transforms_published(), 1u) << "same frame: nothing new";
  EXPECT_FALSE(pub.use_camera_frame("bad frame", dds::wall_time_ns()));
  EXPECT_FALSE(pub.use_camera_frame(std::string(200, 'x'), dds::wall_time_ns()));
  EXPECT_FALSE(pub.use_camera_frame(std::string("a\x01", 2), dds::wall_time_ns()));
  EXPECT_EQ(pub.camera_frame(), "cam0_optical");
  EXPECT_TRUE(pub.use_camera_frame("left_hand_camera_optical", dds::wall_time_ns()));
  EXPECT_EQ(pub.transforms_published(), 2u);
  TfSample s;
  ASSERT_TRUE(take_tf(s));
  ASSERT_EQ(s.m.transforms._length, 1u);
  EXPECT_STREQ(s.m.transforms._buffer[0].header.frame_id, "world_base");
  EXPECT_STREQ(s.m.transforms._buffer[0].child_frame_id, "left_hand_camera_optical") << "keep-last 1: the newest";
}

TEST_F(FramePublisherTest, InvalidFrameNamesAreRefused) {
  EXPECT_THROW(controller::FramePublisher(participant, hand_eye(), frames("", "cam", "")), Error);
  EXPECT_THROW(controller::FramePublisher(participant, hand_eye(), frames("base", "two words", "")), Error);
}

TEST_F(FramePublisherTest, TargetIsAPoseStampedInTheBaseFrame) {
  dds::RawReader reader(participant, &geometry_msgs_msg_dds__PoseStamped__desc, "rt/cam7/grconv/target",
                        topics::kTargetQos);
  controller::FramePublisher pub(participant, hand_eye(), frames("base", "cam", "rt/cam7/grconv/target"));
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d(1, 0, 0)).toRotationMatrix();  // gripper pointing down
  tcp.translation() = Eigen::Vector3d(0.7, 0.1, -0.05);
  pub.publish_target(tcp, 1'700'000'000'123'456'789);
  PoseSample s;
  ASSERT_TRUE(eventually([&] { return reader.take_into(&s.m); }, 5000ms));
  EXPECT_STREQ(s.m.header.frame_id, "base");
  EXPECT_EQ(s.m.header.stamp.sec, 1'700'000'000);
  EXPECT_EQ(s.m.header.stamp.nanosec, 123'456'789u);
  const geometry_msgs_msg_dds__Vector3_ p{s.m.pose.position.x, s.m.pose.position.y, s.m.pose.position.z};
  expect_near(as_isometry(p, s.m.pose.orientation), tcp, 1e-9);
  EXPECT_GE(s.m.pose.orientation.w, 0.0);
  EXPECT_EQ(pub.targets_published(), 1u);
}

}  // namespace
}  // namespace grconv::testing
