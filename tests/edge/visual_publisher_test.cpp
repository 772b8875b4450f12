// The edge node's visual thread over real Cyclone DDS in this process: what a reader of rt/grconv/overlay gets
// is the rendered overlay (rgb8, the frame's stamp and frame_id), rt/grconv/markers carries the markers; each
// topic keeps to its rate however fast frames are offered; a rate of 0 creates no writer; a warm offer and
// publication allocate nothing.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <opencv2/core.hpp>

#include "common/allocation_count.hpp"
#include "common/eventually.hpp"
#include "common/loopback_dds.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "grconv-edge/visual_publisher.hpp"
#include "model/base/error.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

camera::Frame test_frame() {
  camera::Frame f;
  f.image.rgb = cv::Mat(120, 160, CV_8UC3, cv::Scalar(30, 60, 90));
  return f;
}

msg::GraspArray test_grasps() {
  msg::GraspArray a;
  a.header.stamp = {1700000123, 456};
  a.header.frame_id = "viz_cam_optical";
  a.roi_x = 20;
  a.roi_y = 0;
  a.roi_width = a.roi_height = 120;
  a.latency.total_ms = 7.5f;
  msg::Grasp g;
  g.u = 80;
  g.v = 60;
  g.angle = 0.4f;
  g.width_px = 40;
  g.jaw_px = 20;
  g.quality = 0.8f;
  g.x = 0.01f;
  g.y = 0.02f;
  g.z = 0.6f;
  g.width_m = 0.05f;
  g.depth_valid = true;
  a.grasps = {g};
  return a;
}

struct ImageSample {
  sensor_msgs_msg_dds__Image_ m{};
  ~ImageSample() { dds_sample_free(&m, &sensor_msgs_msg_dds__Image__desc, DDS_FREE_CONTENTS); }
};
struct MarkersSample {
  visualization_msgs_msg_dds__MarkerArray_ m{};
  ~MarkersSample() { dds_sample_free(&m, &visualization_msgs_msg_dds__MarkerArray__desc, DDS_FREE_CONTENTS); }
};

class VisualPublisherTest : public ::testing::Test {
 protected:
  // Leased first (members are built before SetUp): the participant must be in this process's own domain.
  DdsTestEnvironment& env = dds_env();
  dds::Participant participant;
  dds::RawReader overlay_reader{participant, &sensor_msgs_msg_dds__Image__desc, topics::kOverlay, topics::kOverlayQos};
  dds::RawReader markers_reader{participant, &visualization_msgs_msg_dds__MarkerArray__desc, topics::kMarkers,
                                topics::kMarkersQos};
};

TEST_F(VisualPublisherTest, OverlayAndMarkersReachAReader) {
  edge::VisualOptions o;
  o.overlay_rate_hz = o.markers_rate_hz = 100;
  edge::VisualPublisher pub(participant, o);
  ASSERT_TRUE(overlay_reader.wait_for_writers(1, 5000ms));
  ASSERT_TRUE(markers_reader.wait_for_writers(1, 5000ms));
  pub.start();
  const camera::Frame frame = test_frame();
  const msg::GraspArray grasps = test_grasps();
  pub.offer(frame, grasps);
  ImageSample img;
  MarkersSample markers;
  ASSERT_TRUE(eventually([&] { return overlay_reader.take_into(&img.m); }, 5000ms)) << pub.error();
  ASSERT_TRUE(eventually([&] { return markers_reader.take_into(&markers.m); }, 5000ms)) << pub.error();

  edge::OverlayImage expected;
  edge::render_overlay(frame.image.rgb, grasps, o.overlay, expected);
  EXPECT_STREQ(img.m.encoding, "rgb8");
  EXPECT_EQ(img.m.width, 160u);
  EXPECT_EQ(img.m.height, 120u);
  EXPECT_EQ(img.m.step, 160u * 3);
  EXPECT_EQ(img.m.is_bigendian, 0);
  EXPECT_STREQ(img.m.header.frame_id, "viz_cam_optical");
  EXPECT_EQ(img.m.header.stamp.sec, 1700000123);
  EXPECT_EQ(img.m.header.stamp.nanosec, 456u);
  ASSERT_EQ(img.m.data._length, expected.rgb.size());
  EXPECT_EQ(std::vector<uint8_t>(img.m.data._buffer, img.m.data._buffer + img.m.data._length), expected.rgb);

  ASSERT_EQ(markers.m.markers._length, 3u);
  EXPECT_EQ(markers.m.markers._buffer[0].action, visualization_msgs_msg_Marker_Constants_DELETEALL);
  EXPECT_EQ(markers.m.markers._buffer[1].type, visualization_msgs_msg_Marker_Constants_LINE_LIST);
  EXPECT_STREQ(markers.m.markers._buffer[1].header.frame_id, "viz_cam_optical");
  EXPECT_STREQ(markers.m.markers._buffer[2].text, "#1 0.80");
  EXPECT_EQ(pub.error(), "");
}

TEST_F(VisualPublisherTest, EachTopicKeepsToItsRate) {
  edge::VisualOptions o;
  o.overlay_rate_hz = 4;
  o.markers_rate_hz = 20;
  edge::VisualPublisher pub(participant, o);
  pub.start();
  const camera::Frame frame = test_frame();
  const msg::GraspArray grasps = test_grasps();
  // Frames offered every 2 ms for one second.
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 1s) {
    pub.offer(frame, grasps);
    std::this_thread::sleep_for(2ms);
  }
  pub.stop();
  // At most rate × 1 s + the first; at least a few (a busy machine may delay the thread, never speed it up).
  EXPECT_LE(pub.overlays_published(), 5u);
  EXPECT_GE(pub.overlays_published(), 2u);
  EXPECT_LE(pub.markers_published(), 21u);
  EXPECT_GE(pub.markers_published(), 5u);
}

TEST_F(VisualPublisherTest, ARateOfZeroCreatesNoWriter) {
  edge::VisualOptions o;
  o.overlay_rate_hz = 0;
  o.markers_rate_hz = 10;
  edge::VisualPublisher pub(participant, o);
  ASSERT_TRUE(markers_reader.wait_for_writers(1, 5000ms));
  EXPECT_EQ(overlay_reader.matched_writers(), 0u);
  o.markers_rate_hz = 0;
  edge::VisualPublisher none(participant, o);
  EXPECT_FALSE(none.enabled());
  o.overlay_rate_hz = -1;
  EXPECT_THROW(edge::VisualPublisher(participant, o), Error);
  o.overlay_rate_hz = NAN;
  EXPECT_THROW(edge::VisualPublisher(participant, o), Error);
}

TEST_F(VisualPublisherTest, WarmOffersAndPublicationsAllocateNothing) {
  edge::VisualOptions o;
  o.overlay_rate_hz = o.markers_rate_hz = 1000;
  edge::VisualPublisher pub(participant, o);
  pub.start();
  const camera::Frame frame = test_frame();
  msg::GraspArray grasps = test_grasps();
  auto offer_and_wait = [&](uint64_t n) {
    while (pub.overlays_published() < n || pub.markers_published() < n) {
      pub.offer(frame, grasps);
      std::this_thread::sleep_for(2ms);
    }
  };
  offer_and_wait(3);
  const long before = allocation_count();
  offer_and_wait(pub.overlays_published() + 10);
  EXPECT_EQ(allocation_count() - before, 0) << "operator new / cv::fastMalloc on the offer and visual threads";
  EXPECT_EQ(pub.error(), "");
}

}  // namespace
}  // namespace grconv::testing
