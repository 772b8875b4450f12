// grconv-edge's overlay and markers as a separate process over the loopback DDS configuration, at their default
// rates (5 Hz), under a namespace: every overlay is the frame of a published grasp array (same stamp and
// frame_id, rgb8, the camera's size) with that array's best grasp drawn on the decoder's rectangle, and every
// marker array starts with DELETEALL and has a gripper per grasp with valid depth.
#include <gtest/gtest.h>

#include <map>

#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "edge_test_support.hpp"
#include "overlay_checks.hpp"
#include "sensor_msgs.h"
#include "visualization_msgs.h"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

struct Overlay {
  int64_t stamp_ns = 0;
  std::string frame_id, encoding;
  uint32_t width = 0, height = 0, step = 0;
  std::vector<uint8_t> data;
};
struct Markers {
  std::vector<int32_t> actions, types;
  std::string frame_id;
};

class VisualsProcess : public ProgramTest {
 protected:
  void SetUp() override {
    dds_env();
    model = write_test_model(dir.str(), ModelKind::float32);
    std::filesystem::create_directories(frames);
    write_scene_frames(frames, 4, 300);
  }
  std::string frames = dir / "frames";
  std::string model;
};

TEST_F(VisualsProcess, OverlayShowsThePublishedBestGraspAndMarkersFollowTheGrasps) {
  dds::Participant participant;
  dds::Reader<msg::GraspArray> grasps(participant, topics::in_namespace("viz1", topics::kGrasps), topics::kGraspsQos);
  dds::RawReader overlay(participant, &sensor_msgs_msg_dds__Image__desc, topics::in_namespace("viz1", topics::kOverlay),
                         topics::kOverlayQos);
  dds::RawReader markers(participant, &visualization_msgs_msg_dds__MarkerArray__desc,
                         topics::in_namespace("viz1", topics::kMarkers), topics::kMarkersQos);
  // The bundled model on the sample scenes (grasps of a real size; the random test model's are a few pixels),
  // frames 0.25 s apart: the 5 Hz default lets each one through.
  auto edge = start("grconv-edge", {"--source", "cornell:" + source_path("scenes"), "--model",
                                    source_path("models/default_int8.grcv"), "--rate", "4", "--frames", "4", "--grasps",
                                    "3", "--namespace", "viz1", "--frame-id", "viz_optical"});
  std::map<int64_t, msg::GraspArray> arrays;
  std::vector<Overlay> overlays;
  std::vector<Markers> marker_arrays;
  sensor_msgs_msg_dds__Image_ img{};
  visualization_msgs_msg_dds__MarkerArray_ ma{};
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  bool exited = false;
  while (std::chrono::steady_clock::now() < deadline) {
    msg::GraspArray a;
    while (grasps.try_take(a)) arrays[a.header.stamp.to_ns()] = a;
    while (overlay.take_into(&img)) {
      Overlay o{int64_t{img.header.stamp.sec} * 1'000'000'000 + img.header.stamp.nanosec,
                img.header.frame_id,
                img.encoding ? img.encoding : "",
                img.width,
                img.height,
                img.step,
                std::vector<uint8_t>(img.data._buffer, img.data._buffer + img.data._length)};
      overlays.push_back(std::move(o));
    }
    while (markers.take_into(&ma)) {
      Markers m;
      for (uint32_t i = 0; i < ma.markers._length; ++i) {
        m.actions.push_back(ma.markers._buffer[i].action);
        m.types.push_back(ma.markers._buffer[i].type);
        if (i == 0) m.frame_id = ma.markers._buffer[i].header.frame_id;
      }
      marker_arrays.push_back(std::move(m));
    }
    if (exited) break;  // one more drain after the process ended
    exited = !edge->running();
    std::this_thread::sleep_for(10ms);
  }
  dds_sample_free(&img, &sensor_msgs_msg_dds__Image__desc, DDS_FREE_CONTENTS);
  dds_sample_free(&ma, &visualization_msgs_msg_dds__MarkerArray__desc, DDS_FREE_CONTENTS);
  ASSERT_EQ(edge->wait(30s), 0) << edge->err();
  ASSERT_FALSE(arrays.empty()) << edge->err();
  ASSERT_FALSE(overlays.empty()) << "no overlay at the default rate; " << edge->err();
  ASSERT_FALSE(marker_arrays.empty()) << "no markers at the default rate; " << edge->err();

  size_t checked = 0, points = 0;
  for (const Overlay& o : overlays) {
    EXPECT_EQ(o.encoding, "rgb8");
    EXPECT_EQ(o.frame_id, "viz_optical");
    ASSERT_EQ(o.width, 640u);
    ASSERT_EQ(o.height, 480u);
    ASSERT_EQ(o.step, 640u * 3);
    ASSERT_EQ(o.data.size(), size_t(o.step) * o.height);
    const auto it = arrays.find(o.stamp_ns);
    if (it == arrays.end()) continue;  // its array was replaced in the reader before this test took it
    const msg::GraspArray& a = it->second;
    if (a.grasps.empty()) continue;
    const Rgb best = edge::quality_colour(a.grasps[0].quality);
    for (const Point2& p : edge_points(a.grasps[0], 0, 0)) {
      const bool near_roi = std::abs(p.col - a.roi_x) < 3 || std::abs(p.col - (a.roi_x + a.roi_width - 1)) < 3 ||
                            std::abs(p.row - a.roi_y) < 3 || std::abs(p.row - (a.roi_y + a.roi_height - 1)) < 3;
      const bool in_label = p.col < 120 && p.row < 26;
      const bool in_cross = std::abs(p.col - a.grasps[0].u) < 6 && std::abs(p.row - a.grasps[0].v) < 6;
      if (near_roi || in_label || in_cross || p.col < 0 || p.row < 0 || p.col > 639 || p.row > 479) continue;
      EXPECT_EQ(pixel_at(o.data.data(), o.width, o.height, p.col, p.row), best)
          << "frame at " << o.stamp_ns << ": best grasp's edge at " << p.col << "," << p.row << " (grasp at "
          << a.grasps[0].u << "," << a.grasps[0].v << ", " << a.grasps[0].width_px << " x " << a.grasps[0].jaw_px
          << ")";
      ++points;
    }
    ++checked;
  }
  EXPECT_GT(checked, 0u) << "no overlay matched a received grasp array by stamp";
  EXPECT_GE(points, 6u) << "too few of the best rectangles' edge points were checked";
  std::printf("[ overlay ] %zu overlays checked against their grasp arrays, %zu edge points\n", checked, points);

  for (const Markers& m : marker_arrays) {
    ASSERT_FALSE(m.actions.empty());
    EXPECT_EQ(m.actions[0], visualization_msgs_msg_Marker_Constants_DELETEALL);
    EXPECT_EQ(m.frame_id, "viz_optical");
    EXPECT_EQ(m.actions.size() % 2, 1u) << "a gripper and a label per grasp";
  }
}

TEST_F(VisualsProcess, RatesOfZeroPublishNeither) {
  dds::Participant participant;
  dds::RawReader overlay(participant, &sensor_msgs_msg_dds__Image__desc, topics::kOverlay, topics::kOverlayQos);
  dds::RawReader markers(participant, &visualization_msgs_msg_dds__MarkerArray__desc, topics::kMarkers,
                         topics::kMarkersQos);
  dds::Reader<msg::GraspArray> grasps(participant, topics::kGrasps, topics::kGraspsQos);
  auto edge = start("grconv-edge", {"--source", "replay:" + frames, "--model", model, "--rate", "4", "--once",
                                    "--overlay-rate", "0", "--markers-rate", "0"});
  msg::GraspArray a;
  ASSERT_TRUE(grasps.take(a, 60s)) << edge->err();
  EXPECT_EQ(overlay.matched_writers(), 0u);
  EXPECT_EQ(markers.matched_writers(), 0u);
  ASSERT_EQ(edge->wait(60s), 0) << edge->err();
  auto bad = start("grconv-edge", {"--source", "replay:" + frames, "--model", model, "--overlay-rate", "-1"});
  EXPECT_NE(bad->wait(30s), 0);
}

}  // namespace
}  // namespace grconv::testing
