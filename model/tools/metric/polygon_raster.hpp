#pragma once
// skimage.draw.polygon (0.19.3) on the pixel grid: a pixel (integer row, col = its centre) belongs to the polygon
// when it is inside, on an edge or on a vertex (O'Rourke's crossing test with 1e-12 vertex tolerance). Rows
// scanned int(max(0, min r)) .. ceil(max r) (negative coordinates clipped to 0), likewise columns; with a shape,
// the maxima are clipped to shape − 1.
#include <cstdint>
#include <vector>

#include "model/runtime/decode/grasp.hpp"

namespace grconv {

enum class PointPosition : uint8_t { outside = 0, inside = 1, vertex = 2, edge = 3 };

// skimage's point_in_polygon for a quadrilateral (corners as [row, col]); x = col, y = row.
PointPosition point_in_quad(const RectCorners& corners, double row, double col);

// One covered run per scanned row: columns [col_begin, col_end) of row `row` (empty runs omitted).
struct PixelRun {
  int64_t row, col_begin, col_end;
};

// The covered pixels as row runs (a rectangle is convex, so each row's pixels are contiguous). shape_h/shape_w
// < 0 means no shape (skimage shape=None). `runs` is cleared and filled.
void rasterise_quad(const RectCorners& corners, int64_t shape_h, int64_t shape_w, std::vector<PixelRun>& runs);

int64_t pixel_count(const std::vector<PixelRun>& runs);

}  // namespace grconv
