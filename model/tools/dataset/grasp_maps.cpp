#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce the reference's rounding: no fused multiply-add
#endif

#include "model/tools/dataset/grasp_maps.hpp"

#include <algorithm>
#include <cmath>

#include "model/base/error.hpp"
#include "model/tools/metric/polygon_raster.hpp"

namespace grconv {
namespace {

void ensure_shape(Tensor& t, int h, int w) {
  if (t.shape != Shape{h, w} || t.numel() != int64_t(h) * w) t = Tensor({h, w});
}

// Paints the compact polygons; calls paint(index, angle, length) for each covered pixel in file order.
template <typename Paint>
void paint_rectangles(const GraspRectangles& rects, int height, int width, Paint paint) {
  std::vector<PixelRun> runs;
  for (const auto& gr : rects) {
    const PixelIndex c = gr.center();
    const double angle = gr.angle(), length = gr.length();
    const RectCorners compact = grasp_corners(double(c.row), double(c.col), angle, length / 3, gr.width());
    rasterise_quad(compact, height, width, runs);
    for (const auto& run : runs)
      for (int64_t col = run.col_begin; col < run.col_end; ++col) paint(size_t(run.row * width + col), angle, length);
  }
}

}  // namespace

void draw_grasp_maps(const GraspRectangles& rects, int height, int width, Tensor& pos, Tensor& angle, Tensor& length) {
  if (height < 1 || width < 1) throw Error("draw_grasp_maps: bad size");
  ensure_shape(pos, height, width);
  ensure_shape(angle, height, width);
  ensure_shape(length, height, width);
  std::fill(pos.data.begin(), pos.data.end(), 0.0f);
  std::fill(angle.data.begin(), angle.data.end(), 0.0f);
  std::fill(length.data.begin(), length.data.end(), 0.0f);
  paint_rectangles(rects, height, width, [&](size_t i, double a, double l) {
    pos.data[i] = 1.0f;
    angle.data[i] = float(a);
    length.data[i] = float(l);
  });
}

void grasp_training_targets(const GraspRectangles& rects, int size, GraspTargets& out) {
  if (size < 2) throw Error("grasp_training_targets: bad size");
  const size_t n = size_t(size) * size_t(size);
  std::vector<double> ang(n, 0.0), len(n, 0.0);
  ensure_shape(out.pos, size, size);
  std::fill(out.pos.data.begin(), out.pos.data.end(), 0.0f);
  paint_rectangles(rects, size, size, [&](size_t i, double a, double l) {
    out.pos.data[i] = 1.0f;
    ang[i] = a;
    len[i] = l;
  });
  ensure_shape(out.cos, size, size);
  ensure_shape(out.sin, size, size);
  ensure_shape(out.width, size, size);
  const double half = double(size) / 2;  // S/2 (S even in practice; the reference uses output_size / 2)
  for (size_t i = 0; i < n; ++i) {
    out.cos.data[i] = float(std::cos(2 * ang[i]));
    out.sin.data[i] = float(std::sin(2 * ang[i]));
    out.width.data[i] = float(std::clamp(len[i], 0.0, half) / half);
  }
}

}  // namespace grconv
