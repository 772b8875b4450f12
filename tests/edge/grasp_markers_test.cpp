// The RViz markers of a grasp array: DELETEALL first, then per grasp with valid depth a LINE_LIST gripper at the
// grasp's point in its frame, jaws width_m apart along the closing axis the grasp angle gives, coloured by
// quality, and a text label with rank and quality; grasps without depth get none; filling allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/allocation_count.hpp"
#include "grconv-edge/grasp_markers.hpp"
#include "grconv-edge/grasp_overlay.hpp"

namespace grconv::testing {
namespace {

msg::Grasp grasp(float x, float y, float z, float width_m, float angle, float quality, bool depth = true) {
  msg::Grasp g;
  g.x = x;
  g.y = y;
  g.z = z;
  g.width_m = width_m;
  g.angle = angle;
  g.quality = quality;
  g.depth_valid = depth;
  return g;
}

msg::GraspArray sample() {
  msg::GraspArray a;
  a.header.stamp = {1700000000, 250};
  a.header.frame_id = "cam_optical";
  a.grasps = {grasp(0.1f, -0.05f, 0.7f, 0.06f, 0.5f, 0.9f), grasp(NAN, NAN, NAN, NAN, 0.1f, 0.8f, false),
              grasp(-0.1f, 0.02f, 0.65f, 0.04f, -1.2f, 0.3f)};
  return a;
}

// A marker-local point rotated by the marker's orientation and moved to its position.
std::array<double, 3> to_frame(const visualization_msgs_msg_dds__Marker_& m, const geometry_msgs_msg_dds__Point_& p) {
  const auto& q = m.pose.orientation;
  // v' = v + 2w(u×v) + 2u×(u×v), u = (x, y, z).
  const double ux = q.x, uy = q.y, uz = q.z, w = q.w;
  const double tx = 2 * (uy * p.z - uz * p.y), ty = 2 * (uz * p.x - ux * p.z), tz = 2 * (ux * p.y - uy * p.x);
  return {p.x + w * tx + (uy * tz - uz * ty) + m.pose.position.x,
          p.y + w * ty + (uz * tx - ux * tz) + m.pose.position.y,
          p.z + w * tz + (ux * ty - uy * tx) + m.pose.position.z};
}

TEST(GraspMarkers, DeleteAllThenAGripperAndALabelPerGraspWithDepth) {
  edge::GraspMarkers builder;
  const msg::GraspArray a = sample();
  const auto& arr = builder.build(a);
  ASSERT_EQ(arr.markers._length, 1u + 2 * 2) << "DELETEALL, then 2 grasps with depth (the one without has none)";
  const auto& reset = arr.markers._buffer[0];
  EXPECT_EQ(reset.action, visualization_msgs_msg_Marker_Constants_DELETEALL);

  for (size_t k = 0; k < 2; ++k) {
    const size_t rank = k == 0 ? 0 : 2;  // the second grasp has no depth
    const msg::Grasp& g = a.grasps[rank];
    const auto& gripper = arr.markers._buffer[1 + 2 * k];
    const auto& label = arr.markers._buffer[2 + 2 * k];
    for (const auto* m : {&gripper, &label}) {
      EXPECT_STREQ(m->header.frame_id, "cam_optical");
      EXPECT_EQ(m->header.stamp.sec, 1700000000);
      EXPECT_EQ(m->header.stamp.nanosec, 250u);
      EXPECT_EQ(m->action, visualization_msgs_msg_Marker_Constants_ADD);
      EXPECT_EQ(m->id, int32_t(rank));
      EXPECT_NEAR(std::hypot(std::hypot(m->pose.orientation.x, m->pose.orientation.y),
                             std::hypot(m->pose.orientation.z, m->pose.orientation.w)),
                  1.0, 1e-12);
    }
    EXPECT_STREQ(gripper.ns, edge::kGripperNs);
    EXPECT_STREQ(label.ns, edge::kLabelNs);
    EXPECT_EQ(gripper.type, visualization_msgs_msg_Marker_Constants_LINE_LIST);
    EXPECT_EQ(label.type, visualization_msgs_msg_Marker_Constants_TEXT_VIEW_FACING);
    EXPECT_DOUBLE_EQ(gripper.pose.position.x, double(g.x));
    EXPECT_DOUBLE_EQ(gripper.pose.position.y, double(g.y));
    EXPECT_DOUBLE_EQ(gripper.pose.position.z, double(g.z));
    const edge::Rgb c = edge::quality_colour(g.quality);
    EXPECT_FLOAT_EQ(gripper.color.r, c[0] / 255.f);
    EXPECT_FLOAT_EQ(gripper.color.g, c[1] / 255.f);
    EXPECT_FLOAT_EQ(gripper.color.a, 1.f);
    ASSERT_EQ(gripper.points._length, edge::GraspMarkers::kPointsPerGripper);
    // The finger tips (points 0 and 2) sit at the grasp's point ± width_m / 2 along the closing axis, which
    // the angle turns anticlockwise on screen from +x: (cos a, -sin a, 0) in the optical frame (y down).
    const auto left = to_frame(gripper, gripper.points._buffer[0]),
               right = to_frame(gripper, gripper.points._buffer[2]);
    const double ca = std::cos(double(g.angle)), sa = std::sin(double(g.angle)), h = double(g.width_m) / 2;
    EXPECT_NEAR(left[0], g.x - h * ca, 1e-6);
    EXPECT_NEAR(left[1], g.y + h * sa, 1e-6);
    EXPECT_NEAR(left[2], g.z, 1e-6);
    EXPECT_NEAR(right[0], g.x + h * ca, 1e-6);
    EXPECT_NEAR(right[1], g.y - h * sa, 1e-6);
    EXPECT_NEAR(std::hypot(right[0] - left[0], right[1] - left[1]), g.width_m, 1e-6) << "jaw opening = width_m";
    // The fingers' other ends are towards the camera (smaller z).
    EXPECT_LT(to_frame(gripper, gripper.points._buffer[1])[2], g.z);
    EXPECT_LT(label.pose.position.z, g.z);
  }
  EXPECT_STREQ(arr.markers._buffer[2].text, "#1 0.90");
  EXPECT_STREQ(arr.markers._buffer[4].text, "#3 0.30");
}

TEST(GraspMarkers, FewerGraspsLeaveOnlyDeleteAll) {
  edge::GraspMarkers builder;
  msg::GraspArray a = sample();
  builder.build(a);
  a.grasps.clear();
  const auto& arr = builder.build(a);
  ASSERT_EQ(arr.markers._length, 1u);
  EXPECT_EQ(arr.markers._buffer[0].action, visualization_msgs_msg_Marker_Constants_DELETEALL);
}

TEST(GraspMarkers, FillingAllocatesNothing) {
  edge::GraspMarkers builder;
  msg::GraspArray a = sample();
  a.grasps.assign(msg::kMaxGrasps, a.grasps[0]);  // every one with depth: the most markers an array gets
  builder.build(a);
  const long before = allocation_count();
  for (int i = 0; i < 5; ++i) ASSERT_EQ(builder.build(a).markers._length, 1u + 2 * msg::kMaxGrasps);
  EXPECT_EQ(allocation_count() - before, 0);
}

}  // namespace
}  // namespace grconv::testing
