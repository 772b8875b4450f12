#pragma once
// A grasp in image pixels and its rotated-rectangle form (docs/pipeline.md). Points are [row, col]; the image
// y axis points down; a positive angle turns anticlockwise on screen from the horizontal.
#include <array>

namespace grconv {

struct Point2 {
  double row = 0, col = 0;
};

using RectCorners = std::array<Point2, 4>;

struct Grasp {
  int row = 0, col = 0;  // centre pixel in the network input (224×224 crop)
  float angle = 0;       // rad, [−π/2, π/2]
  float length = 0;      // px, the gripper opening (along the closing axis)
  float width = 0;       // px, the jaw size = length / 2
  float quality = 0;     // the smoothed Q map at the centre
};

// The reference Grasp.as_gr corners: p0→p1 is the closing axis (length), p1→p2 the jaw (width) direction.
RectCorners grasp_corners(double row, double col, double angle, double length, double width);
inline RectCorners grasp_corners(const Grasp& g) { return grasp_corners(g.row, g.col, g.angle, g.length, g.width); }

}  // namespace grconv
