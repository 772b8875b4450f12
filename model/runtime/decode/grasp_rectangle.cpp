#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce the reference's rounding: no fused multiply-add
#endif

#include "model/runtime/decode/grasp_rectangle.hpp"

#include <cmath>
#include <numbers>

#include "model/base/error.hpp"

namespace grconv {

double py_mod(double a, double b) {
  // numpy's npy_divmod: fmod, then move into the divisor's sign.
  double mod = std::fmod(a, b);
  if (mod != 0.0) {
    if ((b < 0) != (mod < 0)) mod += b;
  } else {
    mod = std::copysign(0.0, b);
  }
  return mod;
}

double GraspRectangle::angle() const {
  const double dx = points[1].col - points[0].col;
  const double dy = points[1].row - points[0].row;
  return py_mod(std::atan2(-dy, dx) + std::numbers::pi / 2, std::numbers::pi) - std::numbers::pi / 2;
}

double GraspRectangle::length() const {
  const double dx = points[1].col - points[0].col;
  const double dy = points[1].row - points[0].row;
  return std::sqrt(dx * dx + dy * dy);
}

double GraspRectangle::width() const {
  const double dy = points[2].col - points[1].col;
  const double dx = points[2].row - points[1].row;
  return std::sqrt(dx * dx + dy * dy);
}

PixelIndex GraspRectangle::center() const {
  double r = 0, c = 0;
  for (const auto& p : points) r += p.row, c += p.col;
  return {int64_t(r / 4.0), int64_t(c / 4.0)};
}

GraspRectangle rectangle_from_grasp(double row, double col, double angle, double length, double width) {
  return {grasp_corners(row, col, angle, length, width)};
}

GraspRectangle rectangle_from_detection(const Grasp& g) {
  // numpy: cos/sin of a float32 scalar are float32; the rest of as_gr promotes to float64.
  const double xo = double(std::cos(g.angle)), yo = double(std::sin(g.angle));
  const double row = g.row, col = g.col, length = g.length, width = double(g.length) / 2;
  const double y1 = row + length / 2 * yo, x1 = col - length / 2 * xo;
  const double y2 = row - length / 2 * yo, x2 = col + length / 2 * xo;
  return {
      RectCorners{Point2{y1 - width / 2 * xo, x1 - width / 2 * yo}, Point2{y2 - width / 2 * xo, x2 - width / 2 * yo},
                  Point2{y2 + width / 2 * xo, x2 + width / 2 * yo}, Point2{y1 + width / 2 * xo, x1 + width / 2 * yo}}};
}

PixelIndex rectangles_center(const GraspRectangles& rects) {
  if (rects.empty()) throw Error("rectangles_center: no rectangles");
  double r = 0, c = 0;
  for (const auto& rect : rects)
    for (const auto& p : rect.points) r += p.row, c += p.col;
  const double n = double(rects.size() * 4);
  return {int64_t(r / n), int64_t(c / n)};
}

void offset_rectangles(GraspRectangles& rects, double d_row, double d_col) {
  for (auto& rect : rects)
    for (auto& p : rect.points) p.row += d_row, p.col += d_col;
}

void rotate_rectangles(GraspRectangles& rects, double angle, double c_row, double c_col) {
  const double r00 = std::cos(-angle), r01 = std::sin(-angle), r10 = -1 * std::sin(-angle), r11 = std::cos(-angle);
  for (auto& rect : rects)
    for (auto& p : rect.points) {
      const double vr = p.row - c_row, vc = p.col - c_col;
      p.row = double(int64_t(r00 * vr + r01 * vc + c_row));  // astype(int): truncation toward zero
      p.col = double(int64_t(r10 * vr + r11 * vc + c_col));
    }
}

void zoom_rectangles(GraspRectangles& rects, double factor, double c_row, double c_col) {
  if (!(factor > 0)) throw Error("zoom_rectangles: factor must be positive");
  const double t = 1 / factor;
  for (auto& rect : rects)
    for (auto& p : rect.points) {
      const double vr = p.row - c_row, vc = p.col - c_col;
      p.row = double(int64_t(t * vr + 0 * vc + c_row));
      p.col = double(int64_t(0 * vr + t * vc + c_col));
    }
}

void scale_rectangles(GraspRectangles& rects, double factor) {
  if (factor == 1.0) return;
  for (auto& rect : rects)
    for (auto& p : rect.points) p.row *= factor, p.col *= factor;
}

}  // namespace grconv
