#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce the reference's rounding: no fused multiply-add
#endif

#include "model/tools/metric/rectangle_metric.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/tools/metric/polygon_raster.hpp"

namespace grconv {
namespace {

// |A ∩ B| for two run lists sorted by (row, col_begin).
int64_t intersection_count(const std::vector<PixelRun>& a, const std::vector<PixelRun>& b) {
  int64_t n = 0;
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (a[i].row != b[j].row) {
      (a[i].row < b[j].row) ? ++i : ++j;
      continue;
    }
    const int64_t lo = std::max(a[i].col_begin, b[j].col_begin), hi = std::min(a[i].col_end, b[j].col_end);
    if (hi > lo) n += hi - lo;
    (a[i].col_end < b[j].col_end) ? ++i : ++j;
  }
  return n;
}

}  // namespace

double rectangle_iou(const GraspRectangle& a, const GraspRectangle& b, double angle_threshold) {
  const double pi = std::numbers::pi;
  if (std::abs(py_mod(a.angle() - b.angle() + pi / 2, pi) - pi / 2) > angle_threshold) return 0.0;
  std::vector<PixelRun> ra, rb;
  rasterise_quad(a.points, -1, -1, ra);
  rasterise_quad(b.points, -1, -1, rb);
  if (ra.empty() || rb.empty()) return 0.0;
  const int64_t inter = intersection_count(ra, rb);
  const int64_t uni = pixel_count(ra) + pixel_count(rb) - inter;
  if (uni == 0) return 0.0;
  return double(inter) / double(uni);
}

double max_iou(const Grasp& detection, const GraspRectangles& ground_truth) {
  const GraspRectangle self = rectangle_from_detection(detection);
  double best = 0;
  for (const auto& gt : ground_truth) best = std::max(best, rectangle_iou(self, gt));
  return best;
}

MatchResult match_detections(const std::vector<Grasp>& detections, const GraspRectangles& ground_truth,
                             double iou_threshold) {
  MatchResult result;
  for (size_t i = 0; i < detections.size(); ++i) {
    const double iou = max_iou(detections[i], ground_truth);
    if (result.best_index < 0 || iou > result.best_iou) {
      result.best_iou = iou;
      result.best_index = int(i);
    }
    if (iou > iou_threshold) result.success = true;
  }
  return result;
}

}  // namespace grconv
