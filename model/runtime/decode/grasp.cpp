#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce the reference's rounding: no fused multiply-add
#endif

#include "model/runtime/decode/grasp.hpp"

#include <cmath>

namespace grconv {

RectCorners grasp_corners(double row, double col, double angle, double length, double width) {
  const double xo = std::cos(angle), yo = std::sin(angle);
  const double y1 = row + length / 2 * yo, x1 = col - length / 2 * xo;
  const double y2 = row - length / 2 * yo, x2 = col + length / 2 * xo;
  return {Point2{y1 - width / 2 * xo, x1 - width / 2 * yo}, Point2{y2 - width / 2 * xo, x2 - width / 2 * yo},
          Point2{y2 + width / 2 * xo, x2 + width / 2 * yo}, Point2{y1 + width / 2 * xo, x1 + width / 2 * yo}};
}

}  // namespace grconv
