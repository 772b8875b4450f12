// What our bound on std_msgs/Header.frame_id (128 bytes; ROS 2 has none) costs on the wire, shown with a real
// peer: grconv-ros2-view-reader (tests/edge/ros2_peer), a plain Cyclone DDS program whose types idlc compiled
// from ROS 2's view of the messages, reads the grasps a writer of ours publishes. Cyclone compares the XTypes
// type information both sides send and refuses to match `string` against `string<128>`, so while our IDL bounds
// frame_id such a program receives nothing, while a reader of our own types receives every array; without the
// bound (GRCONV_FRAME_ID_BOUNDED=0) it receives them too. The same program built from our own IDL is the control:
// it must match and receive either way. rmw_cyclonedds_cpp sends no type information: ROS 2
// nodes match either way (docs/ros2.md, "frame_id's bound").
#include <gtest/gtest.h>

#include <chrono>
#include <regex>
#include <thread>

#include "common/child_process.hpp"
#include "common/loopback_dds.hpp"
#include "common/program_test.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

class FrameIdBound : public ProgramTest {
 protected:
  void SetUp() override { dds_env(); }
};

TEST_F(FrameIdBound, APlainDdsReaderWithRos2TypesMatchesOnlyWithoutTheBound) {
  const std::string topic = "rt/bound_test/grconv/grasps";
  dds::Participant participant;
  dds::Writer<msg::GraspArray> writer(participant, topic, topics::kGraspsQos);
  dds::Reader<msg::GraspArray> ours(participant, topic, topics::kGraspsQos);
  ChildProcess peer({GRCONV_ROS2_VIEW_READER, topic, "3"}, dir / "peer.out", dir / "peer.err");
  // The control: the same program built from our IDL (bound included) must match and receive.
  ChildProcess control({GRCONV_OURS_VIEW_READER, topic, "3"}, dir / "control.out", dir / "control.err");
  msg::GraspArray a;
  a.header.frame_id = "camera_color_optical_frame";
  a.camera_id = "bound_test";
  a.grasps.resize(2);
  uint64_t ours_received = 0;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {  // the peer's whole life: it may take a while to start
    a.header.stamp = msg::Time::from_ns(dds::wall_time_ns());
    ++a.frame_number;
    writer.write(a);
    msg::GraspArray got;
    while (ours.try_take(got)) ++ours_received;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(peer.wait(30s), 0) << peer.err();
  ASSERT_EQ(control.wait(30s), 0) << control.err();
  std::smatch c;
  const std::string control_out = control.out();
  ASSERT_TRUE(std::regex_search(control_out, c, std::regex(R"(matched_writers=(\d+) arrays=(\d+))"))) << control_out;
  EXPECT_GE(std::stol(c[1]), 1) << "the program with our own types matches";
  EXPECT_GT(std::stol(c[2]), 0) << control_out;
  EXPECT_NE(control_out.find("frame_id=camera_color_optical_frame"), std::string::npos) << control_out;
  const std::string out = peer.out();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(R"(matched_writers=(\d+) arrays=(\d+))"))) << out;
  const long matched = std::stol(m[1]), arrays = std::stol(m[2]);
  EXPECT_GT(ours_received, 10u) << "a reader of our own types receives the arrays";
  std::printf("[ bound ] frame_id bounded: %d; plain ROS 2-typed reader: %ld matched writers, %ld arrays\n",
              GRCONV_FRAME_ID_BOUNDED, matched, arrays);
  if (GRCONV_FRAME_ID_BOUNDED) {
    EXPECT_EQ(matched, 0) << "Cyclone matched string<128> with string: update docs/ros2.md";
    EXPECT_EQ(arrays, 0);
  } else {
    EXPECT_GE(matched, 1);
    EXPECT_GT(arrays, 0);
  }
}

}  // namespace
}  // namespace grconv::testing
