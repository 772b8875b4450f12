#pragma once
// A picture for people: the network's view of the frame with the detected grasps drawn as rectangles (best in
// green, others in yellow, ground truth in thin blue when given), and the smoothed Q map alongside.
#include <vector>

#include <opencv2/core.hpp>

#include "model/base/tensor.hpp"
#include "model/runtime/decode/grasp.hpp"
#include "model/runtime/decode/grasp_rectangle.hpp"

namespace grconv {

// rgb_view: CV_8UC3 (R,G,B) of the network input's size (resized to the Q map's size if it differs);
// q_map: [H, W]. Returns a BGR image (2W × H) ready for cv::imwrite.
cv::Mat draw_grasp_overlay(const cv::Mat& rgb_view, const Tensor& q_map, const std::vector<Grasp>& grasps,
                           const GraspRectangles* ground_truth = nullptr);

}  // namespace grconv
