#include "grconv-edge/grasp_overlay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "model/base/error.hpp"
#include "model/runtime/decode/grasp.hpp"

namespace grconv::edge {
namespace {

// A 3×5 pixel font for the latency line ("12.3 ms"): one row per uint8_t, bit 2 = left column.
struct Glyph {
  char c;
  uint8_t rows[5];
};
constexpr Glyph kFont[] = {{'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}},
                           {'3', {7, 1, 7, 1, 7}}, {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}},
                           {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}}, {'8', {7, 5, 7, 5, 7}},
                           {'9', {7, 5, 7, 1, 7}}, {'.', {0, 0, 0, 0, 2}}, {'m', {0, 0, 7, 7, 5}},
                           {'s', {0, 3, 6, 1, 6}}, {' ', {0, 0, 0, 0, 0}}};
constexpr int kTextScale = 3;  // font pixels → image pixels

class Canvas {
 public:
  explicit Canvas(OverlayImage& img) : img_(img) {}
  void put(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= int(img_.width) || y >= int(img_.height)) return;
    std::memcpy(&img_.rgb[(size_t(y) * img_.width + size_t(x)) * 3], c.data(), 3);
  }
  void square(int x, int y, int size, const Rgb& c) {
    const int lo = -(size - 1) / 2;
    for (int dy = lo; dy < lo + size; ++dy)
      for (int dx = lo; dx < lo + size; ++dx) put(x + dx, y + dy, c);
  }
  // From (x0, y0) to (x1, y1) in overlay pixels, `thickness` px wide (a square pen).
  void line(double x0, double y0, double x1, double y1, int thickness, const Rgb& c) {
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
    const double span = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
    // Far outside the image (a peer's nonsense cannot reach here, but a huge rectangle would be slow): skip.
    if (span > 8.0 * (img_.width + img_.height)) return;
    const int steps = std::max(1, int(std::ceil(2 * span)));  // half-pixel steps: no gaps between samples
    for (int i = 0; i <= steps; ++i) {
      const double t = double(i) / steps;
      square(int(std::lround(x0 + (x1 - x0) * t)), int(std::lround(y0 + (y1 - y0) * t)), thickness, c);
    }
  }
  void text(int x, int y, const char* s, const Rgb& fg, const Rgb& bg) {
    const int n = int(std::strlen(s));
    for (int py = y - 2; py < y + 5 * kTextScale + 2; ++py)
      for (int px = x - 2; px < x + n * 4 * kTextScale + 2; ++px) put(px, py, bg);
    for (int i = 0; i < n; ++i) {
      const Glyph* g = std::find_if(std::begin(kFont), std::end(kFont), [&](const Glyph& f) { return f.c == s[i]; });
      if (g == std::end(kFont)) continue;
      for (int r = 0; r < 5; ++r)
        for (int col = 0; col < 3; ++col)
          if (g->rows[r] & (4 >> col))
            for (int sy = 0; sy < kTextScale; ++sy)
              for (int sx = 0; sx < kTextScale; ++sx)
                put(x + (i * 4 + col) * kTextScale + sx, y + r * kTextScale + sy, fg);
    }
  }

 private:
  OverlayImage& img_;
};

void draw_grasp(Canvas& canvas, const msg::Grasp& g, double ox, double oy, int thickness, const Rgb& colour) {
  const RectCorners c = grasp_corners(g.v, g.u, g.angle, g.width_px, g.jaw_px);
  for (int i = 0; i < 4; ++i) {
    const Point2& a = c[size_t(i)];
    const Point2& b = c[size_t((i + 1) % 4)];
    canvas.line(a.col - ox, a.row - oy, b.col - ox, b.row - oy, thickness, colour);
  }
}

}  // namespace

Rgb quality_colour(float quality) {
  const float q = std::isfinite(quality) ? std::clamp(quality, 0.f, 1.f) : 0.f;
  return {uint8_t(std::lround(255.f * (1.f - q))), uint8_t(std::lround(255.f * q)), 0};
}

void render_overlay(const cv::Mat& frame_rgb, const msg::GraspArray& grasps, const OverlayOptions& options,
                    OverlayImage& out) {
  if (frame_rgb.empty() || frame_rgb.type() != CV_8UC3) throw Error("overlay: the frame is not an 8-bit RGB image");
  int x0 = 0, y0 = 0, w = frame_rgb.cols, h = frame_rgb.rows;
  if (options.roi_only && grasps.roi_width > 0 && grasps.roi_height > 0) {
    // The ROI clipped to the frame (a crop may reach past the border, which the network saw as padding).
    x0 = std::clamp(grasps.roi_x, 0, frame_rgb.cols - 1);
    y0 = std::clamp(grasps.roi_y, 0, frame_rgb.rows - 1);
    w = std::min(grasps.roi_x + grasps.roi_width, frame_rgb.cols) - x0;
    h = std::min(grasps.roi_y + grasps.roi_height, frame_rgb.rows) - y0;
    if (w <= 0 || h <= 0) x0 = y0 = 0, w = frame_rgb.cols, h = frame_rgb.rows;
  }
  out.width = uint32_t(w);
  out.height = uint32_t(h);
  out.origin_x = x0;
  out.origin_y = y0;
  out.rgb.resize(size_t(w) * size_t(h) * 3);  // no reallocation once the size is known
  for (int y = 0; y < h; ++y)
    std::memcpy(&out.rgb[size_t(y) * size_t(w) * 3], frame_rgb.ptr<uint8_t>(y0 + y) + size_t(x0) * 3, size_t(w) * 3);

  Canvas canvas(out);
  if (grasps.roi_width > 0 && grasps.roi_height > 0) {
    const double l = grasps.roi_x - x0, t = grasps.roi_y - y0;
    const double r = l + grasps.roi_width - 1, b = t + grasps.roi_height - 1;
    canvas.line(l, t, r, t, 1, kRoiColour);
    canvas.line(r, t, r, b, 1, kRoiColour);
    canvas.line(r, b, l, b, 1, kRoiColour);
    canvas.line(l, b, l, t, 1, kRoiColour);
  }
  const size_t n = std::min(grasps.grasps.size(), size_t(std::max(0, options.max_grasps)));
  // Worst first, so the best is drawn last, on top.
  for (size_t i = n; i-- > 1;)
    draw_grasp(canvas, grasps.grasps[i], x0, y0, 1, quality_colour(grasps.grasps[i].quality));
  if (n > 0) {
    const msg::Grasp& best = grasps.grasps[0];
    draw_grasp(canvas, best, x0, y0, kBestThickness, quality_colour(best.quality));
    const int cx = int(std::lround(best.u - x0)), cy = int(std::lround(best.v - y0));
    canvas.line(cx - 4, cy, cx + 4, cy, 1, kBestCentreColour);
    canvas.line(cx, cy - 4, cx, cy + 4, 1, kBestCentreColour);
  }
  char latency[32];
  std::snprintf(latency, sizeof latency, "%.1f ms", double(std::clamp(grasps.latency.total_ms, 0.f, 99999.f)));
  canvas.text(4, 4, latency, {255, 255, 255}, {0, 0, 0});
}

}  // namespace grconv::edge
