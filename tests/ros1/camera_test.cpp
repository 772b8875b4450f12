// ros1: camera topics with a real roscore on 127.0.0.1: grconv-camera-replay --to ros1:NS (a camera driver's
// topics over TCPROS) → grconv-edge --source ros1:NS → grconv-echo over DDS. The grasps equal those of the
// same frames through the file source; a driver that dies makes the node wait and it recovers; the latency from
// the camera stamp to the GraspArray. And the md5s that make a ROS 1 driver's topics match ours.
#include <gtest/gtest.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "common/camera_topic_checks.hpp"
#include "common/dds_subscribers.hpp"
#include "common/loopback_dds.hpp"
#include "common/program_test.hpp"
#include "ros1/ros_master.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

TEST(Ros1SensorMsgs, Md5sumsAreThoseOfRos1Drivers) {
  EXPECT_STREQ(ros::message_traits::md5sum<sensor_msgs::Image>(), "060021388200f6f0f447d0fcd9c64743");
  EXPECT_STREQ(ros::message_traits::md5sum<sensor_msgs::CameraInfo>(), "c9a58c1b0b154e0e6da7578cb991d214");
  EXPECT_STREQ(ros::message_traits::datatype<sensor_msgs::Image>(), "sensor_msgs/Image");
}

class Ros1Camera : public RosMasterTest {
 protected:
  const std::string model = source_path("models/default_int8.grcv");
  const std::string scenes = "cornell:" + source_path("scenes");

  void SetUp() override {
    dds_env();
    for (const char* p : {"grconv-edge", "grconv-echo", "grconv-camera-replay"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    RosMasterTest::SetUp();
  }
};

TEST_F(Ros1Camera, GraspsEqualTheFileSourceOnTheSameFrames) {
  auto ref_echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "4", "--timeout", "120"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << ref_echo->err();
  auto ref_edge = start("grconv-edge", {"--source", scenes, "--model", model, "--rate", "1", "--once", "--crop",
                                        "centre", "--grasps", "3"});
  ASSERT_EQ(ref_edge->wait(120s), 0) << ref_edge->err();
  ASSERT_EQ(ref_echo->wait(30s), 0) << ref_echo->err() << ref_edge->err();
  std::map<std::string, json> reference;
  for (const json& a : json_lines(ref_echo->out())) reference[a["source_frame"]] = a;
  ASSERT_EQ(reference.size(), 4u);

  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "4", "--timeout", "120"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();
  auto edge = start("grconv-edge", {"--source", "ros1:cam1", "--model", model, "--grasps", "3", "--frames", "4"});
  auto replay = start("grconv-camera-replay",
                      {"--to", "ros1:cam1", scenes, "--rate", "2", "--frames", "40", "--depth-encoding", "32FC1",
                       "--frame-id", "ros1_cam_optical", "--wait-for-subscriber", "30", "-v"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err() << replay->err();
  ASSERT_EQ(echo->wait(30s), 0) << echo->err() << edge->err();
  replay->signal(SIGTERM);
  ASSERT_EQ(replay->wait(10s), 0) << replay->err();
  const auto stamps = published_stamps(replay->err());
  const auto arrays = json_lines(echo->out());
  ASSERT_EQ(arrays.size(), 4u);
  for (const json& a : arrays) {
    EXPECT_EQ(a["header"]["frame_id"], "ros1_cam_optical");
    const auto it = stamps.find(header_stamp_ns(a["header"]));
    ASSERT_NE(it, stamps.end()) << "the GraspArray stamp is a published camera stamp: " << a["header"];
    ASSERT_TRUE(reference.count(it->second)) << it->second;
    ASSERT_NO_FATAL_FAILURE(expect_same_grasps(a, reference.at(it->second), it->second));
  }
}

TEST_F(Ros1Camera, ReportsWaitingForSourceWhenTheDriverDiesAndRecovers) {
  expect_waiting_for_source_until_the_driver_returns(dir, "ros1:cam2", scenes, model);
}

// docs/edge.md quotes the numbers this prints (the Cornell samples, 640x480, 16UC1 depth, 10 Hz).
TEST_F(Ros1Camera, LatencyFromCameraStampToGraspArray) {
  measure_stamp_latency(dir, "ros1", "ros1:latency_cam", scenes, model);
}

// One bad message from the camera driver never stops the node: each is a counted, named skip and
// the frames after it come out as grasps.
TEST_F(Ros1Camera, ALongFrameIdIsACountedSkip) {
  expect_rides_through_bad_frame(dir, "ros1:bad_id", scenes, model, "long-frame-id", "more than 128");
}

TEST_F(Ros1Camera, ANulInTheFrameIdIsACountedSkip) {
  expect_rides_through_bad_frame(dir, "ros1:nul_id", scenes, model, "control-frame-id", "frame_id has byte 0x00");
}

TEST_F(Ros1Camera, AStampBeyondInt32SecondsIsRefusedNotWrapped) {
  expect_rides_through_bad_frame(dir, "ros1:stamp32", scenes, model, "stamp-beyond-int32", "does not fit int32");
}

TEST_F(Ros1Camera, OneFutureStampCostsThatFrameOnly) {
  expect_rides_through_bad_frame(dir, "ros1:future", scenes, model, "future-stamp", "clock jump");
}

TEST_F(Ros1Camera, ADriverRestartingOnItsDeviceClockIsFollowed) {
  expect_rides_through_bad_frame(dir, "ros1:restart", scenes, model, "clock-restart", "clock jump");
}

TEST_F(Ros1Camera, Rep117InfiniteDepthIsMissingDepthNotAFailure) {
  expect_rides_through_bad_frame(dir, "ros1:rep117", scenes, model, "inf-depth", "", 14 - 4, {},
                                 {"--depth-encoding", "32FC1"});
}

TEST_F(Ros1Camera, AnEmptyImageIsACountedSkip) {
  expect_rides_through_bad_frame(dir, "ros1:empty", scenes, model, "empty-image", "data has 0 bytes");
}

TEST_F(Ros1Camera, AnImageOverTheSizeLimitIsRefusedBeforeDecoding) {
  // 2 Hz: roscpp keeps one image per topic, and on a loaded machine the next frame could replace the 64 MiB one in
  // that queue before the callback runs (the bound works either way; the count is what this checks).
  expect_rides_through_bad_frame(dir, "ros1:oversize", scenes, model, "oversize-image", "larger than the limit", 1, {},
                                 {}, 2);
}

// --crop full needs square frames: 640x480 ones are refused with the reason, and the node stays up.
TEST_F(Ros1Camera, CropFullOnANonSquareCameraIsARefusalNotAnExit) {
  auto status = start("grconv-echo", {"rt/grconv/status", "--timeout", "120"});
  auto edge = start("grconv-edge",
                    {"--source", "ros1:square", "--model", model, "--crop", "full", "--status-period", "0.25"});
  auto replay = start("grconv-camera-replay",
                      {"--to", "ros1:square", scenes, "--rate", "5", "--frames", "6", "--wait-for-subscriber", "30"});
  ASSERT_EQ(replay->wait(60s), 0) << replay->err();
  const std::string reason = "--crop full needs square images, these are 640x480";
  EXPECT_TRUE(eventually(
      [&] {
        const auto s = json_lines(status->out());
        return !s.empty() && s.back()["frames_corrupt"].get<uint64_t>() >= 3 &&
               s.back()["message"].get<std::string>().find(reason) != std::string::npos;
      },
      20s))
      << status->out() << edge->err();
  EXPECT_TRUE(edge->running()) << edge->err();
  edge->signal(SIGTERM);
  EXPECT_EQ(edge->wait(30s), 0) << edge->err();
  status->signal(SIGTERM);
  status->wait(10s);
}

}  // namespace
}  // namespace grconv::testing
