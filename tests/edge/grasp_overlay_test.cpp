// The overlay image's pixels: each grasp's rectangle lies on the decoder's own corners (grasp_corners of the
// sample's u, v, angle, width_px, jaw_px), in its quality's colour, the best one 3 px wide and on top, the ROI
// outlined, the latency printed, the frame untouched elsewhere; --overlay-roi crops to the network's window;
// a warm render allocates nothing.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "common/allocation_count.hpp"
#include "grconv-edge/grasp_overlay.hpp"
#include "model/base/error.hpp"
#include "overlay_checks.hpp"

namespace grconv::testing {
namespace {

constexpr uint8_t kGrey = 90;

msg::Grasp grasp(float u, float v, float angle, float width, float quality) {
  msg::Grasp g;
  g.u = u;
  g.v = v;
  g.angle = angle;
  g.width_px = width;
  g.jaw_px = width / 2;
  g.quality = quality;
  return g;
}

msg::GraspArray sample_grasps() {
  msg::GraspArray a;
  a.roi_x = 40;
  a.roi_y = 20;
  a.roi_width = a.roi_height = 200;
  a.latency.total_ms = 12.5f;
  a.grasps = {grasp(100, 90, 0.6f, 50, 0.9f), grasp(190, 170, -0.3f, 36, 0.4f)};
  return a;
}

class GraspOverlay : public ::testing::Test {
 protected:
  cv::Mat frame{240, 320, CV_8UC3, cv::Scalar(kGrey, kGrey, kGrey)};
  msg::GraspArray grasps = sample_grasps();
  edge::OverlayOptions options;
  OverlayImage out;
};

TEST_F(GraspOverlay, RectanglesLieOnTheDecoderCornersInTheirQualityColour) {
  edge::render_overlay(frame, grasps, options, out);
  ASSERT_EQ(out.width, 320u);
  ASSERT_EQ(out.height, 240u);
  ASSERT_EQ(out.rgb.size(), 320u * 240 * 3);
  const Rgb best = edge::quality_colour(0.9f), second = edge::quality_colour(0.4f);
  ASSERT_NE(best, second);
  for (const Point2& p : edge_points(grasps.grasps[0], 0, 0))
    EXPECT_EQ(at(out, p.col, p.row), best) << p.col << "," << p.row;
  // The best one is 3 px wide: 1 px off its edge is still drawn, 4.5 px off is the frame again.
  for (const Point2& p : edge_points(grasps.grasps[0], 0, 0, 1.0)) EXPECT_EQ(at(out, p.col, p.row), best);
  for (const Point2& p : edge_points(grasps.grasps[0], 0, 0, 4.5))
    EXPECT_EQ(at(out, p.col, p.row), (Rgb{kGrey, kGrey, kGrey}));
  for (const Point2& p : edge_points(grasps.grasps[1], 0, 0))
    EXPECT_TRUE(near_colour(out.rgb.data(), out.width, out.height, p.col, p.row, second)) << p.col << "," << p.row;
  for (const Point2& p : edge_points(grasps.grasps[1], 0, 0, 3.5))
    EXPECT_EQ(at(out, p.col, p.row), (Rgb{kGrey, kGrey, kGrey}));
  // The best grasp's centre is crossed; the inside of its rectangle off the cross is the frame.
  EXPECT_EQ(at(out, 100, 90), edge::kBestCentreColour);
  // 10 px along the closing axis (cos 0.6, -sin 0.6) from the centre: inside, 15 px from the jaw edges.
  EXPECT_EQ(at(out, 100 + 10 * std::cos(0.6), 90 - 10 * std::sin(0.6)), (Rgb{kGrey, kGrey, kGrey}));
  // The ROI's outline, and the frame outside everything.
  EXPECT_EQ(at(out, 40 + 150, 20), edge::kRoiColour);
  EXPECT_EQ(at(out, 40, 20 + 150), edge::kRoiColour);
  EXPECT_EQ(at(out, 40 + 199, 20 + 30), edge::kRoiColour);
  EXPECT_EQ(at(out, 300, 230), (Rgb{kGrey, kGrey, kGrey}));
}

TEST_F(GraspOverlay, RectangleFollowsTheGraspAngle) {
  // The same grasp turned by 90 degrees: its long edges' points move to where the short edges were.
  grasps.grasps = {grasp(160, 120, 0.f, 60, 1.f)};
  edge::render_overlay(frame, grasps, options, out);
  const Rgb c = edge::quality_colour(1.f);
  EXPECT_EQ(at(out, 160 - 30, 120), c);  // closing axis along +u: the jaw edges are at u ± 30
  EXPECT_NE(at(out, 160, 120 - 30), c);
  grasps.grasps[0].angle = float(M_PI / 2);
  edge::render_overlay(frame, grasps, options, out);
  EXPECT_EQ(at(out, 160, 120 - 30), c);  // now along -v (anticlockwise on screen)
  EXPECT_NE(at(out, 160 - 30, 120), c);
}

TEST_F(GraspOverlay, OnlyTheTopGraspsAreDrawn) {
  options.max_grasps = 1;
  edge::render_overlay(frame, grasps, options, out);
  for (const Point2& p : edge_points(grasps.grasps[1], 0, 0))
    EXPECT_FALSE(near_colour(out.rgb.data(), out.width, out.height, p.col, p.row, edge::quality_colour(0.4f)));
}

TEST_F(GraspOverlay, LatencyIsPrintedInTheTopLeftCorner) {
  edge::render_overlay(frame, grasps, options, out);
  int white = 0, black = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 100; ++x) {
      const Rgb p = at(out, x, y);
      white += p == Rgb{255, 255, 255};
      black += p == Rgb{0, 0, 0};
    }
  EXPECT_GT(white, 50) << "glyph pixels";
  EXPECT_GT(black, 200) << "the label's background";
  // Another latency prints other pixels.
  const std::vector<uint8_t> first = out.rgb;
  grasps.latency.total_ms = 87.0f;
  edge::render_overlay(frame, grasps, options, out);
  EXPECT_NE(first, out.rgb);
}

TEST_F(GraspOverlay, RoiOnlyCropsToTheNetworkWindow) {
  options.roi_only = true;
  edge::render_overlay(frame, grasps, options, out);
  ASSERT_EQ(out.width, 200u);
  ASSERT_EQ(out.height, 200u);
  EXPECT_EQ(out.origin_x, 40);
  EXPECT_EQ(out.origin_y, 20);
  const Rgb best = edge::quality_colour(0.9f);
  for (const Point2& p : edge_points(grasps.grasps[0], 40, 20)) EXPECT_EQ(at(out, p.col, p.row), best);
  EXPECT_EQ(at(out, 150, 0), edge::kRoiColour);  // the window's own border is the image's
  // A window reaching past the frame is clipped to it.
  grasps.roi_x = 200;
  edge::render_overlay(frame, grasps, options, out);
  EXPECT_EQ(out.width, 120u);
  EXPECT_EQ(out.origin_x, 200);
}

TEST_F(GraspOverlay, NonsenseGraspsDrawNothingAndDoNotCrash) {
  grasps.grasps = {grasp(NAN, 10, 0, 20, 0.5f), grasp(1e30f, -1e30f, 0, 1e30f, 2.f), grasp(10, 10, NAN, 20, NAN)};
  edge::render_overlay(frame, grasps, options, out);
  EXPECT_EQ(at(out, 300, 230), (Rgb{kGrey, kGrey, kGrey}));
  EXPECT_THROW(edge::render_overlay(cv::Mat(10, 10, CV_8UC1), grasps, options, out), Error);
}

TEST_F(GraspOverlay, WarmRenderAllocatesNothing) {
  edge::render_overlay(frame, grasps, options, out);
  const long before = allocation_count();
  for (int i = 0; i < 5; ++i) {
    grasps.latency.total_ms = float(10 + i);
    edge::render_overlay(frame, grasps, options, out);
  }
  EXPECT_EQ(allocation_count() - before, 0);
}

}  // namespace
}  // namespace grconv::testing
