// The ros2: source in one process with a camera peer of its own on real Cyclone DDS (loopback configuration,
// a test domain): an image over camera::kMaxImageBytes and a frame_id over 128 bytes are refused with the reason
// (the reader's types take both, so neither is dropped unseen), and the next good pair is delivered.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "common/camera_sources.hpp"
#include "common/eventually.hpp"
#include "common/loopback_dds.hpp"
#include "drivers/camera/ros2/camera_topic_types.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/views/image_views.hpp"
#include "drivers/dds/dds.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

struct Peer {
  dds::Participant participant{dds_env().domain()};
  dds::QosSpec qos{dds::Reliability::reliable, dds::Durability::volatile_, 4};
  dds::RawWriter colour{participant, camera::ros_image_type(), "rt/inproc/color/image_raw", qos};
  dds::RawWriter depth{participant, camera::ros_image_type(), "rt/inproc/aligned_depth_to_color/image_raw", qos};
  dds::RawWriter info{participant, camera::ros_camera_info_type(), "rt/inproc/color/camera_info", qos};
  std::vector<uint8_t> rgb = std::vector<uint8_t>(size_t(320) * 240 * 3, 90);
  std::vector<float> metres = std::vector<float>(size_t(320) * 240, 0.7f);

  static void header(grconv_camera_dds__Header_& h, int64_t stamp, const std::string& frame_id) {
    h.stamp.sec = int32_t(stamp / 1'000'000'000);
    h.stamp.nanosec = uint32_t(stamp % 1'000'000'000);
    h.frame_id = const_cast<char*>(frame_id.c_str());
  }
  void pair(int64_t stamp, const std::string& frame_id, size_t colour_bytes = 0) {
    camera::CameraInfoSample i{};
    header(i.header, stamp, frame_id);
    i.width = 320;
    i.height = 240;
    i.distortion_model = const_cast<char*>("plumb_bob");
    const double k[9] = {250, 0, 159.5, 0, 250, 119.5, 0, 0, 1};
    std::copy(k, k + 9, i.k);
    info.write(&i);
    std::vector<uint8_t> big;
    if (colour_bytes) big.assign(colour_bytes, 1);
    camera::CameraImage c{};
    header(c.header, stamp, frame_id);
    c.width = 320;
    c.height = 240;
    c.step = 960;
    c.encoding = const_cast<char*>("rgb8");
    c.data._buffer = colour_bytes ? big.data() : rgb.data();
    c.data._length = c.data._maximum = uint32_t(colour_bytes ? big.size() : rgb.size());
    colour.write(&c);
    camera::CameraImage d{};
    header(d.header, stamp, frame_id);
    d.width = 320;
    d.height = 240;
    d.step = 1280;
    d.encoding = const_cast<char*>("32FC1");
    d.data._buffer = reinterpret_cast<uint8_t*>(metres.data());
    d.data._length = d.data._maximum = uint32_t(metres.size() * 4);
    depth.write(&d);
  }
};

TEST(Ros2ImageSource, OversizeImagesAndLongFrameIdsAreRefusedWithTheReasonThenTheStreamGoesOn) {
  camera::SourceOptions o;
  o.dds_domain = int(dds_env().domain());
  std::vector<std::string> log;
  o.log = [&](const std::string& line) { log.push_back(line); };
  add_linked_camera_sources();
  auto source = camera::open_source("ros2:inproc", o);
  Peer peer;
  ASSERT_TRUE(peer.colour.wait_for_readers(1, 30s) && peer.depth.wait_for_readers(1, 30s) &&
              peer.info.wait_for_readers(1, 30s));
  // The source takes while the peer writes (its readers keep the newest image of each topic only).
  camera::Frame frame;
  bool delivered = false;
  std::thread capture([&] { delivered = source->next(frame); });
  const int64_t t0 = dds::wall_time_ns();
  // Each bad pair is taken and refused (counted) before the next one is written over it.
  peer.pair(t0, "cam_optical", camera::kMaxImageBytes + 1024);
  ASSERT_TRUE(eventually([&] { return source->corrupt() >= 1; }, 30s));
  const uint64_t after_oversize = source->corrupt();
  peer.pair(t0 + 100'000'000, std::string(200, 'f'));
  ASSERT_TRUE(eventually([&] { return source->corrupt() > after_oversize; }, 30s));
  peer.pair(t0 + 200'000'000, "cam_optical");
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (source->delivered() == 0 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  source->stop();  // ends a next() still waiting, so that a failure is not a hang
  capture.join();
  ASSERT_TRUE(delivered);
  EXPECT_EQ(frame.capture_wall_ns, t0 + 200'000'000) << "the good pair after the bad ones";
  EXPECT_EQ(frame.frame_id, "cam_optical");
  EXPECT_GE(source->corrupt(), 2u);
  std::string all;
  for (const std::string& l : log) all += l + "\n";
  EXPECT_NE(all.find("larger than the limit of 67108864"), std::string::npos) << all;
  EXPECT_NE(all.find("frame_id of 200 bytes, more than 128"), std::string::npos) << all;
}

}  // namespace
}  // namespace grconv::testing
