#pragma once
// The grasps as RViz markers (visualization_msgs/MarkerArray): a DELETEALL first, so markers of an earlier
// frame with more grasps vanish, then for each grasp with valid depth a parallel-jaw gripper (a LINE_LIST: two
// fingers `width_m` apart reaching the surface point, the palm joining them, a stem towards the camera) at the
// grasp's point in the camera's optical frame, turned by the grasp angle and coloured by quality, and a text
// label "#rank quality" behind it. The C message lives in buffers sized once for the most grasps an array holds,
// so filling it allocates nothing.
#include <array>
#include <cstdint>
#include <vector>

#include "drivers/dds/messages.hpp"
#include "visualization_msgs.h"

namespace grconv::edge {

inline constexpr double kFingerLength = 0.04;  // m, also the stem's length
inline constexpr double kLineWidth = 0.004;    // m
inline constexpr double kLabelHeight = 0.02;   // m
inline constexpr const char* kGripperNs = "grconv_grippers";
inline constexpr const char* kLabelNs = "grconv_labels";

class GraspMarkers {
 public:
  GraspMarkers();
  GraspMarkers(const GraspMarkers&) = delete;
  GraspMarkers& operator=(const GraspMarkers&) = delete;

  // Fills the message for `grasps` (at most msg::kMaxGrasps of them, best first) and returns it; valid until
  // the next call.
  const visualization_msgs_msg_dds__MarkerArray_& build(const msg::GraspArray& grasps);

  static constexpr size_t kPointsPerGripper = 8;  // four segments

 private:
  struct Slot {
    std::array<geometry_msgs_msg_dds__Point_, kPointsPerGripper> points{};
    std::array<char, 32> text{};
  };
  std::vector<visualization_msgs_msg_dds__Marker_> markers_;  // 1 + 2 × kMaxGrasps
  std::vector<Slot> slots_;
  std::array<char, msg::kMaxFrameId + 1> frame_id_{};  // the array's frame_id, copied into every header
  visualization_msgs_msg_dds__MarkerArray_ array_{};
};

// The rotation about the optical axis that turns +x onto a grasp's closing axis (angle anticlockwise on screen,
// image y down): the quaternion (x, y, z, w).
std::array<double, 4> grasp_orientation(float angle);

}  // namespace grconv::edge
