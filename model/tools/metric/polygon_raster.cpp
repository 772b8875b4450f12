#include "model/tools/metric/polygon_raster.hpp"

#include <algorithm>
#include <cmath>

namespace grconv {

PointPosition point_in_quad(const RectCorners& corners, double row, double col) {
  constexpr double eps = 1e-12;
  constexpr int n = 4;
  int64_t l_cross = 0, r_cross = 0;
  double x1 = corners[n - 1].col - col, y1 = corners[n - 1].row - row;
  for (int i = 0; i < n; ++i) {
    const double x0 = corners[size_t(i)].col - col, y0 = corners[size_t(i)].row - row;
    if (-eps < x0 && x0 < eps && -eps < y0 && y0 < eps) return PointPosition::vertex;
    if ((y0 > 0) != (y1 > 0)) {
      const double xi = (x0 * y1 - x1 * y0) / (y1 - y0);
      if (xi > 0) ++r_cross;
    }
    if ((y0 < 0) != (y1 < 0)) {
      const double xi = (x0 * y1 - x1 * y0) / (y1 - y0);
      if (xi < 0) ++l_cross;
    }
    x1 = x0;
    y1 = y0;
  }
  if ((r_cross & 1) != (l_cross & 1)) return PointPosition::edge;
  if (r_cross & 1) return PointPosition::inside;
  return PointPosition::outside;
}

void rasterise_quad(const RectCorners& corners, int64_t shape_h, int64_t shape_w, std::vector<PixelRun>& runs) {
  runs.clear();
  double rmin = corners[0].row, rmax = rmin, cmin = corners[0].col, cmax = cmin;
  for (const auto& p : corners) {
    if (!std::isfinite(p.row) || !std::isfinite(p.col)) return;  // a NaN corner covers nothing
    rmin = std::min(rmin, p.row), rmax = std::max(rmax, p.row);
    cmin = std::min(cmin, p.col), cmax = std::max(cmax, p.col);
  }
  const int64_t minr = int64_t(std::max(0.0, rmin)), minc = int64_t(std::max(0.0, cmin));
  int64_t maxr = int64_t(std::ceil(rmax)), maxc = int64_t(std::ceil(cmax));
  if (shape_h >= 0) maxr = std::min(shape_h - 1, maxr);
  if (shape_w >= 0) maxc = std::min(shape_w - 1, maxc);
  for (int64_t r = minr; r <= maxr; ++r) {
    int64_t begin = -1;
    for (int64_t c = minc; c <= maxc + 1; ++c) {
      const bool in = c <= maxc && point_in_quad(corners, double(r), double(c)) != PointPosition::outside;
      if (in && begin < 0) begin = c;
      if (!in && begin >= 0) {
        runs.push_back({r, begin, c});
        begin = -1;
      }
    }
  }
}

int64_t pixel_count(const std::vector<PixelRun>& runs) {
  int64_t n = 0;
  for (const auto& r : runs) n += r.col_end - r.col_begin;
  return n;
}

}  // namespace grconv
