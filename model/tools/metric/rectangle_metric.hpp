#pragma once
// The rectangle metric (docs/pipeline.md): pixel-raster IoU of two rotated rectangles, zero when their angles
// differ by more than 30° modulo π; a detection succeeds when some detected grasp has IoU > 0.25 with some
// ground-truth rectangle.
#include <vector>

#include "model/runtime/decode/grasp.hpp"
#include "model/runtime/decode/grasp_rectangle.hpp"

namespace grconv {

inline constexpr double kDefaultAngleThreshold = 3.14159265358979323846 / 6.0;
inline constexpr double kDefaultIouThreshold = 0.25;

// GraspRectangle.iou(other, angle_threshold): 0 when |(a − b + π/2) mod π − π/2| > threshold, else
// |A ∩ B| / |A ∪ B| over rasterised pixels (0 when either polygon covers no pixel).
double rectangle_iou(const GraspRectangle& a, const GraspRectangle& b, double angle_threshold = kDefaultAngleThreshold);

// Grasp.max_iou: the best IoU of a detection against every ground-truth rectangle (0 when there is none).
double max_iou(const Grasp& detection, const GraspRectangles& ground_truth);

struct MatchResult {
  bool success = false;
  double best_iou = 0;  // best over all detections
  int best_index = -1;  // the detection that reached best_iou (−1: none)
};

// calculate_iou_match: success iff any detection has max_iou > iou_threshold (strict).
MatchResult match_detections(const std::vector<Grasp>& detections, const GraspRectangles& ground_truth,
                             double iou_threshold = kDefaultIouThreshold);

}  // namespace grconv
