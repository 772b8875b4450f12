#pragma once
// A received GraspArray as the grasp planner takes it: each msg::Grasp (image point, angle, quality and the
// deprojected camera-frame point) as a task::CameraGrasp, in the array's order (best first).
#include <vector>

#include "calib/task/grasp_plan.hpp"
#include "drivers/dds/messages.hpp"

namespace grconv::msg {

// Replaces `out`'s contents, reusing its capacity (no allocation while the array fits).
void to_camera_grasps(const GraspArray& array, std::vector<task::CameraGrasp>& out);

}  // namespace grconv::msg
