#pragma once
// Where the overlay's rectangles must be: points on the edges of a grasp's rectangle as the decoder defines it
// (grasp_corners), and the overlay's pixel at a point (grasp_overlay_test, visuals_process_test).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "grconv-edge/grasp_overlay.hpp"
#include "model/runtime/decode/grasp.hpp"

namespace grconv::testing {

using edge::OverlayImage;
using edge::Rgb;

inline Rgb pixel_at(const uint8_t* rgb, uint32_t width, uint32_t height, double x, double y) {
  const int ix = int(std::lround(x)), iy = int(std::lround(y));
  EXPECT_TRUE(ix >= 0 && iy >= 0 && ix < int(width) && iy < int(height)) << x << "," << y;
  if (ix < 0 || iy < 0 || ix >= int(width) || iy >= int(height)) return {0, 0, 0};
  const uint8_t* p = &rgb[(size_t(iy) * width + size_t(ix)) * 3];
  return {p[0], p[1], p[2]};
}
inline Rgb at(const OverlayImage& img, double x, double y) {
  return pixel_at(img.rgb.data(), img.width, img.height, x, y);
}
// True when the pixel at (x, y) or one of its 8 neighbours has colour c: a 1 px line drawn through sub-pixel
// corners passes within a pixel of any point of the ideal edge.
inline bool near_colour(const uint8_t* rgb, uint32_t width, uint32_t height, double x, double y, const Rgb& c) {
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int ix = int(std::lround(x)) + dx, iy = int(std::lround(y)) + dy;
      if (ix < 0 || iy < 0 || ix >= int(width) || iy >= int(height)) continue;
      const uint8_t* p = &rgb[(size_t(iy) * width + size_t(ix)) * 3];
      if (Rgb{p[0], p[1], p[2]} == c) return true;
    }
  return false;
}

// Points on each edge of the grasp's rectangle (as the decoder defines it), away from the corners, in overlay
// pixels; `outward` px off the edge, away from the centre.
inline std::vector<Point2> edge_points(const msg::Grasp& g, double origin_x, double origin_y, double outward = 0) {
  const RectCorners c = grasp_corners(g.v, g.u, g.angle, g.width_px, g.jaw_px);
  std::vector<Point2> points;
  for (int i = 0; i < 4; ++i) {
    const Point2 a = c[size_t(i)], b = c[size_t((i + 1) % 4)];
    for (double t : {0.3, 0.5, 0.7}) {
      Point2 p{a.row + (b.row - a.row) * t, a.col + (b.col - a.col) * t};
      // Outward along the edge's normal: the component of (p - centre) perpendicular to the edge.
      const double dr = p.row - g.v, dc = p.col - g.u;
      const double er = b.row - a.row, ec = b.col - a.col, en = std::hypot(er, ec);
      const double along = (dr * er + dc * ec) / (en * en);
      double nr = dr - along * er, nc = dc - along * ec;
      const double nn = std::hypot(nr, nc);
      if (nn > 0) nr /= nn, nc /= nn;
      points.push_back({p.row + outward * nr - origin_y, p.col + outward * nc - origin_x});
    }
  }
  return points;
}

}  // namespace grconv::testing
