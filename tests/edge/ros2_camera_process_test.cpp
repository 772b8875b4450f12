// ros2: camera topics over real processes on the loopback DDS configuration: grconv-camera-replay (a camera
// driver's topics) → grconv-edge --source ros2:NS → grconv-echo.
//  - the grasps equal those of --source replay: on the same frames;
//  - out-of-sync pairs, wrong encodings and sizes are counted in the status topic and never used;
//  - a camera driver that dies: the node reports waiting-for-source and recovers when it returns;
//  - latency from the camera stamp to the GraspArray received, p50 and p99.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "common/camera_topic_checks.hpp"
#include "common/dds_subscribers.hpp"
#include "drivers/dds/dds.hpp"
#include "edge_test_support.hpp"
#include "sensor_msgs.h"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

class Ros2Camera : public ProgramTest {
 protected:
  std::string frames = dir / "frames";
  std::string model;

  void SetUp() override {
    dds_env();
    for (const char* p : {"grconv-edge", "grconv-echo", "grconv-camera-replay"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    model = write_test_model(dir.str(), ModelKind::float32);
    std::filesystem::create_directories(frames);
  }

  void add_frames(int count, int width = 320, int height = 240) {
    write_scene_frames(frames, count, 300, width, height);
  }

  static std::vector<json> statuses(const Process& echo) { return json_lines(echo.out()); }
};

TEST_F(Ros2Camera, GraspsEqualTheReplaySourceOnTheSameFrames) {
  add_frames(4);
  // The reference: the same folder through --source replay:.
  auto ref_echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "4", "--timeout", "120"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << ref_echo->err();
  auto ref_edge = start("grconv-edge",
                        {"--source", "replay:" + frames, "--model", model, "--rate", "1", "--once", "--grasps", "3"});
  ASSERT_EQ(ref_edge->wait(120s), 0) << ref_edge->err();
  ASSERT_EQ(ref_echo->wait(30s), 0) << ref_echo->err() << ref_edge->err();
  std::map<std::string, json> reference;
  for (const json& a : json_lines(ref_echo->out())) reference[a["source_frame"]] = a;
  ASSERT_EQ(reference.size(), 4u);

  for (const char* depth_encoding : {"32FC1", "16UC1"}) {
    SCOPED_TRACE(depth_encoding);
    auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "6", "--timeout", "120"});
    ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();
    auto edge = start("grconv-edge", {"--source", "ros2:test_cam", "--model", model, "--grasps", "3", "--frames", "6",
                                      "--status-period", "0.5"});
    auto replay = start("grconv-camera-replay",
                        {"--to", "ros2:test_cam", frames, "--rate", "2", "--frames", "40", "--depth-encoding",
                         depth_encoding, "--frame-id", "test_cam_optical", "--wait-for-subscriber", "30", "-v"});
    ASSERT_EQ(edge->wait(120s), 0) << edge->err() << replay->err();
    ASSERT_EQ(echo->wait(30s), 0) << echo->err() << edge->err();
    replay->signal(SIGTERM);
    ASSERT_EQ(replay->wait(10s), 0) << replay->err();
    const auto stamps = published_stamps(replay->err());
    const auto arrays = json_lines(echo->out());
    ASSERT_EQ(arrays.size(), 6u);
    for (const json& a : arrays) {
      EXPECT_EQ(a["header"]["frame_id"], "test_cam_optical") << "header.frame_id is the camera's";
      const auto it = stamps.find(header_stamp_ns(a["header"]));
      ASSERT_NE(it, stamps.end()) << "the GraspArray stamp is a published camera stamp: " << a["header"];
      const json& ref = reference.at(it->second);
      EXPECT_EQ(a["roi_x"], ref["roi_x"]);
      EXPECT_EQ(a["image_width"], 320);
      // 16-bit millimetres round the depth: the network sees other depth values, so only 32FC1 is exact.
      if (std::string(depth_encoding) != "32FC1") continue;
      ASSERT_NO_FATAL_FAILURE(expect_same_grasps(a, ref, it->second));
      for (size_t i = 0; i < a["grasps"].size(); ++i)
        EXPECT_NEAR(a["grasps"][i]["z"].get<double>(), ref["grasps"][i]["z"].get<double>(), 1e-5)
            << it->second << " grasp " << i;
    }
  }
}

TEST_F(Ros2Camera, ReportsWaitingForSourceWhenTheDriverDiesAndRecovers) {
  add_frames(2);
  expect_waiting_for_source_until_the_driver_returns(dir, "ros2:dying_cam", frames, model);
}

// Camera stamp → GraspArray received by a subscriber, with the bundled int8 model on 640x480 frames at 10 Hz
// (docs/edge.md quotes the numbers this prints).
TEST_F(Ros2Camera, LatencyFromCameraStampToGraspArray) {
  add_frames(4, 640, 480);
  measure_stamp_latency(dir, "ros2", "ros2:latency_cam", frames, source_path("models/default_int8.grcv"));
}

// A peer of our own writes the messages, so the test chooses stamps, encodings and sizes.
class CameraPeer {
 public:
  CameraPeer()
      : participant_(dds_env().domain()),
        colour_(participant_, &sensor_msgs_msg_dds__Image__desc, "rt/peer_cam/color/image_raw", qos()),
        depth_(participant_, &sensor_msgs_msg_dds__Image__desc, "rt/peer_cam/aligned_depth_to_color/image_raw", qos()),
        info_(participant_, &sensor_msgs_msg_dds__CameraInfo__desc, "rt/peer_cam/color/camera_info", qos()) {}
  static dds::QosSpec qos() { return {dds::Reliability::best_effort, dds::Durability::volatile_, 5}; }
  bool wait_matched() {
    return colour_.wait_for_readers(1, 30s) && depth_.wait_for_readers(1, 30s) && info_.wait_for_readers(1, 30s);
  }

  void info(int64_t stamp, uint32_t w, uint32_t h) {
    sensor_msgs_msg_dds__CameraInfo_ m{};
    header(m.header, stamp);
    m.width = w;
    m.height = h;
    m.distortion_model = const_cast<char*>("plumb_bob");
    double d[5] = {};
    m.d._buffer = d;
    m.d._length = m.d._maximum = 5;
    const double k[9] = {250, 0, w / 2.0 - 0.5, 0, 250, h / 2.0 - 0.5, 0, 0, 1};
    std::copy(k, k + 9, m.k);
    info_.write(&m);
  }
  void colour(int64_t stamp, const cv::Mat& rgb, const char* encoding = "rgb8") {
    image(colour_, stamp, rgb, encoding);
  }
  void depth(int64_t stamp, const cv::Mat& metres, const char* encoding = "32FC1") {
    image(depth_, stamp, metres, encoding);
  }

 private:
  static void header(std_msgs_msg_dds__Header_& h, int64_t stamp) {
    h.stamp.sec = int32_t(stamp / 1'000'000'000);
    h.stamp.nanosec = uint32_t(stamp % 1'000'000'000);
    std::snprintf(h.frame_id, sizeof h.frame_id, "peer_optical");
  }
  static void image(dds::RawWriter& w, int64_t stamp, const cv::Mat& m, const char* encoding) {
    sensor_msgs_msg_dds__Image_ msg{};
    header(msg.header, stamp);
    msg.width = uint32_t(m.cols);
    msg.height = uint32_t(m.rows);
    msg.encoding = const_cast<char*>(encoding);
    msg.step = uint32_t(m.step[0]);
    msg.data._buffer = m.data;
    msg.data._length = msg.data._maximum = uint32_t(m.step[0] * size_t(m.rows));
    w.write(&msg);
  }
  dds::Participant participant_;
  dds::RawWriter colour_, depth_, info_;
};

TEST_F(Ros2Camera, OutOfSyncPairsWrongEncodingsAndSizesAreCountedAndNeverUsed) {
  auto status = start("grconv-echo", {"rt/grconv/status", "--timeout", "300"});
  auto grasps = start("grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << grasps->err();
  auto edge = start("grconv-edge", {"--source", "ros2:peer_cam", "--model", model, "--status-period", "0.25", "-v"});
  CameraPeer peer;
  ASSERT_TRUE(peer.wait_matched());
  // The node's threads run once it has settled discovery: its first status sample says so.
  ASSERT_TRUE(eventually([&] { return !statuses(*status).empty(); }, 60s)) << edge->err();
  cv::Mat rgb, depth, small_rgb, small_depth;
  make_scene(7, rgb, depth, 320, 240);
  make_scene(8, small_rgb, small_depth, 256, 224);
  const int64_t period = 100'000'000, t0 = dds::wall_time_ns();
  int64_t t = t0;
  auto step = [&] {
    t += period;
    std::this_thread::sleep_for(60ms);  // best effort: give the reader time to take each sample
  };
  peer.info(t, 320, 240);
  std::this_thread::sleep_for(50ms);  // as a camera driver sends it: the camera_info a little before the images
  peer.colour(t, rgb);
  peer.depth(t, depth);  // good pair 1
  step();
  peer.info(t, 320, 240);
  peer.colour(t, rgb);
  peer.depth(t + period * 7 / 10, depth);  // 0.7 period apart: unpaired
  step();
  step();
  peer.colour(t, rgb, "mono8");  // rejected (encoding)
  peer.depth(t, depth);
  step();
  peer.colour(t, rgb);
  peer.depth(t, small_depth);  // rejected (depth size)
  step();
  peer.colour(t, rgb);
  peer.depth(t, depth, "8UC1");  // rejected (encoding)
  step();
  peer.colour(t, small_rgb);  // rejected (size change)
  step();
  peer.colour(t - 3 * period, rgb);  // out of order
  step();
  peer.colour(t, rgb);
  peer.depth(t, depth);  // good pair 2
  const int64_t last_good = t;
  auto last = [&] {
    const auto s = statuses(*status);
    return s.empty() ? json() : s.back();
  };
  EXPECT_TRUE(eventually(
      [&] {
        const json s = last();
        return !s.is_null() && s["frames_captured"] == 2 && s["frames_published"] == 2;
      },
      30s))
      << status->out() << edge->err();
  // Two status samples later still only the two: nothing else reached the pipeline.
  const size_t seen = statuses(*status).size();
  ASSERT_TRUE(eventually([&] { return statuses(*status).size() >= seen + 2; }, 30s)) << edge->err();
  const json s = last();
  EXPECT_EQ(s["frames_captured"], 2) << "only the two good pairs reach the pipeline";
  EXPECT_GE(s["frames_corrupt"].get<uint64_t>(), 4u) << edge->err();
  EXPECT_GE(s["frames_dropped"].get<uint64_t>(), 2u) << edge->err();
  const std::string log = edge->err();
  for (const char* why : {"unpaired", "'mono8' is not supported", "does not match colour 320x240",
                          "'8UC1' is not supported", "size changed from 320x240 to 256x224", "out of order"})
    EXPECT_NE(log.find(why), std::string::npos) << why << " in " << log;
  edge->signal(SIGTERM);
  EXPECT_EQ(edge->wait(30s), 0) << edge->err();
  grasps->signal(SIGTERM);
  grasps->wait(10s);
  const auto arrays = json_lines(grasps->out());
  ASSERT_EQ(arrays.size(), 2u) << grasps->out();
  EXPECT_EQ(header_stamp_ns(arrays[0]["header"]), t0);
  EXPECT_EQ(header_stamp_ns(arrays[1]["header"]), last_good);
  EXPECT_EQ(arrays[1]["header"]["frame_id"], "peer_optical");
  status->signal(SIGTERM);
  status->wait(10s);
}

// One bad message from the camera driver never stops the node: each is a counted, named skip and
// the frames after it come out as grasps. Over DDS a frame_id longer than our messages' bound is read (the
// reader's header is unbounded) and refused by the source with the reason, not dropped without a word.
TEST_F(Ros2Camera, ALongFrameIdIsACountedSkipNotASilentDrop) {
  add_frames(2);
  expect_rides_through_bad_frame(dir, "ros2:bad_id", frames, model, "long-frame-id", "more than 128");
}

TEST_F(Ros2Camera, AControlByteInTheFrameIdIsACountedSkip) {
  add_frames(2);
  expect_rides_through_bad_frame(dir, "ros2:ctl_id", frames, model, "control-frame-id", "frame_id has byte 0x01");
}

TEST_F(Ros2Camera, OneFutureStampCostsThatFrameOnly) {
  add_frames(2);
  expect_rides_through_bad_frame(dir, "ros2:future", frames, model, "future-stamp", "clock jump");
}

TEST_F(Ros2Camera, ADriverRestartingOnItsDeviceClockIsFollowed) {
  add_frames(2);
  expect_rides_through_bad_frame(dir, "ros2:restart", frames, model, "clock-restart", "clock jump");
}

TEST_F(Ros2Camera, Rep117InfiniteDepthIsMissingDepthNotAFailure) {
  add_frames(2);
  expect_rides_through_bad_frame(dir, "ros2:rep117", frames, model, "inf-depth", "", 14 - 4, {},
                                 {"--depth-encoding", "32FC1"});
}

TEST_F(Ros2Camera, AnEmptyImageIsACountedSkip) {
  add_frames(2);
  expect_rides_through_bad_frame(dir, "ros2:empty", frames, model, "empty-image", "data has 0 bytes");
}

}  // namespace
}  // namespace grconv::testing
