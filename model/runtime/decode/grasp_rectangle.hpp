#pragma once
// Ground-truth and predicted grasp rectangles as the reference's GraspRectangle (docs/pipeline.md): four
// [row, col] corners, p0→p1 the closing axis. Properties and transforms reproduce the reference's arithmetic,
// including where it truncates points to integers (rotate, zoom) and its floor-modulo angle.
#include <array>
#include <cstdint>
#include <vector>

#include "model/runtime/decode/grasp.hpp"

namespace grconv {

struct PixelIndex {
  int64_t row = 0, col = 0;
  bool operator==(const PixelIndex&) const = default;
};

struct GraspRectangle {
  RectCorners points;

  double angle() const;       // (atan2(−dy, dx) + π/2) mod π − π/2, in [−π/2, π/2) (Python floor modulo)
  double length() const;      // |p1 − p0|
  double width() const;       // |p2 − p1|
  PixelIndex center() const;  // mean of the corners, truncated toward zero (numpy astype(int))
};

using GraspRectangles = std::vector<GraspRectangle>;

// Grasp(center, angle, length, width).as_gr in float64 (used for Jacquard ground truth and any double grasp).
GraspRectangle rectangle_from_grasp(double row, double col, double angle, double length, double width);

// The rectangle of a detected grasp with the reference's dtypes: detect_grasps builds Grasp from float32 map
// values, so cos/sin and the half sizes are float32 and only the final sums are float64.
GraspRectangle rectangle_from_detection(const Grasp& grasp);

// Python's float % (numpy remainder): result has the sign of the divisor.
double py_mod(double a, double b);

// Mean of all corners of all rectangles, truncated (GraspRectangles.center). Throws grconv::Error when empty.
PixelIndex rectangles_center(const GraspRectangles& rects);

// In-place transforms (GraspRectangle.offset / rotate / zoom / scale). rotate and zoom truncate the points to
// integers as the reference does; offset and scale keep fractions.
void offset_rectangles(GraspRectangles& rects, double d_row, double d_col);
void rotate_rectangles(GraspRectangles& rects, double angle, double c_row, double c_col);
void zoom_rectangles(GraspRectangles& rects, double factor, double c_row, double c_col);
void scale_rectangles(GraspRectangles& rects, double factor);

}  // namespace grconv
