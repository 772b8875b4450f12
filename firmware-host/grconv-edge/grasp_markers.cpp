#include "grconv-edge/grasp_markers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "grconv-edge/grasp_overlay.hpp"

namespace grconv::edge {
namespace {

char kEmpty[1] = "";  // unbounded IDL strings are char*: Cyclone writes every one, so none may be null
char kGripperNsBuf[] = "grconv_grippers";
char kLabelNsBuf[] = "grconv_labels";

void clear(visualization_msgs_msg_dds__Marker_& m, const char* frame_id) {
  m = visualization_msgs_msg_dds__Marker_{};
  std::memcpy(m.header.frame_id, frame_id, sizeof m.header.frame_id);  // both NUL-terminated, same size
  m.ns = kEmpty;
  m.texture_resource = kEmpty;
  m.texture.format = kEmpty;
  m.text = kEmpty;
  m.mesh_resource = kEmpty;
  m.mesh_file.filename = kEmpty;
  m.pose.orientation.w = 1;
}

geometry_msgs_msg_dds__Point_ point(double x, double z) { return {x, 0, z}; }

}  // namespace

std::array<double, 4> grasp_orientation(float angle) {
  // Anticlockwise on screen with y down is a negative turn about the optical z axis (which points away).
  const double half = -double(angle) / 2;
  return {0, 0, std::sin(half), std::cos(half)};
}

GraspMarkers::GraspMarkers() : markers_(1 + 2 * msg::kMaxGrasps), slots_(msg::kMaxGrasps) {
  array_.markers._buffer = markers_.data();
  array_.markers._maximum = uint32_t(markers_.size());
  array_.markers._release = false;
}

const visualization_msgs_msg_dds__MarkerArray_& GraspMarkers::build(const msg::GraspArray& grasps) {
  const size_t id_len = std::min(grasps.header.frame_id.size(), msg::kMaxFrameId);
  std::memcpy(frame_id_.data(), grasps.header.frame_id.data(), id_len);
  frame_id_[id_len] = '\0';
  const builtin_interfaces_msg_dds__Time_ stamp{grasps.header.stamp.sec, grasps.header.stamp.nanosec};

  size_t n = 0;
  visualization_msgs_msg_dds__Marker_& reset = markers_[n++];
  clear(reset, frame_id_.data());
  reset.header.stamp = stamp;
  reset.action = visualization_msgs_msg_Marker_Constants_DELETEALL;

  const size_t count = std::min(grasps.grasps.size(), msg::kMaxGrasps);
  for (size_t i = 0; i < count; ++i) {
    const msg::Grasp& g = grasps.grasps[i];
    if (!g.depth_valid || !std::isfinite(g.x) || !std::isfinite(g.y) || !std::isfinite(g.z) ||
        !std::isfinite(g.width_m) || !std::isfinite(g.angle))
      continue;
    const auto q = grasp_orientation(g.angle);
    const Rgb c = quality_colour(g.quality);
    Slot& slot = slots_[i];

    visualization_msgs_msg_dds__Marker_& gripper = markers_[n++];
    clear(gripper, frame_id_.data());
    gripper.header.stamp = stamp;
    gripper.ns = kGripperNsBuf;
    gripper.id = int32_t(i);
    gripper.type = visualization_msgs_msg_Marker_Constants_LINE_LIST;
    gripper.action = visualization_msgs_msg_Marker_Constants_ADD;
    gripper.pose.position = {g.x, g.y, g.z};
    gripper.pose.orientation = {q[0], q[1], q[2], q[3]};
    gripper.scale.x = kLineWidth;
    gripper.color = {c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, 1.f};
    // Local frame: x the closing axis, z the approach (the optical axis): fingers end at the surface (z = 0).
    const double half = g.width_m / 2, L = kFingerLength;
    slot.points = {point(-half, 0),  point(-half, -L), point(half, 0), point(half, -L),
                   point(-half, -L), point(half, -L),  point(0, -L),   point(0, -2 * L)};
    gripper.points._buffer = slot.points.data();
    gripper.points._length = gripper.points._maximum = uint32_t(slot.points.size());
    gripper.points._release = false;

    visualization_msgs_msg_dds__Marker_& label = markers_[n++];
    clear(label, frame_id_.data());
    label.header.stamp = stamp;
    label.ns = kLabelNsBuf;
    label.id = int32_t(i);
    label.type = visualization_msgs_msg_Marker_Constants_TEXT_VIEW_FACING;
    label.action = visualization_msgs_msg_Marker_Constants_ADD;
    label.pose = gripper.pose;
    // Behind the stem, towards the camera: the optical z axis of the grasp's point.
    label.pose.position.z = g.z - 2 * L - kLabelHeight;
    label.scale.z = kLabelHeight;
    label.color = {1.f, 1.f, 1.f, 1.f};
    std::snprintf(slot.text.data(), slot.text.size(), "#%zu %.2f", i + 1, double(g.quality));
    label.text = slot.text.data();
  }
  array_.markers._length = uint32_t(n);
  return array_;
}

}  // namespace grconv::edge
