#include "model/runtime/decode/grasp_overlay.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "model/base/error.hpp"

namespace grconv {
namespace {

void draw_rect(cv::Mat& img, const RectCorners& c, const cv::Scalar& colour, int thickness) {
  for (size_t k = 0; k < 4; ++k) {
    const Point2& a = c[k];
    const Point2& b = c[(k + 1) % 4];
    // Closing-axis sides (p0→p1, p2→p3) thicker: they are where the fingers go.
    const int t = (k % 2 == 0) ? thickness + 1 : thickness;
    cv::line(img, cv::Point(int(std::lround(a.col)), int(std::lround(a.row))),
             cv::Point(int(std::lround(b.col)), int(std::lround(b.row))), colour, t, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat draw_grasp_overlay(const cv::Mat& rgb_view, const Tensor& q_map, const std::vector<Grasp>& grasps,
                           const GraspRectangles* ground_truth) {
  if (q_map.shape.size() != 2) throw Error("draw_grasp_overlay: Q map must be [H, W]");
  const int h = int(q_map.shape[0]), w = int(q_map.shape[1]);
  if (rgb_view.empty() || rgb_view.type() != CV_8UC3) throw Error("draw_grasp_overlay: CV_8UC3 image expected");
  cv::Mat view;
  if (rgb_view.rows != h || rgb_view.cols != w) cv::resize(rgb_view, view, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  else view = rgb_view;
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  if (ground_truth)
    for (const auto& gt : *ground_truth) draw_rect(bgr, gt.points, cv::Scalar(255, 128, 0), 1);
  for (size_t i = grasps.size(); i-- > 0;) {
    const cv::Scalar colour = i == 0 ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 220, 255);
    draw_rect(bgr, rectangle_from_detection(grasps[i]).points, colour, 1);
    cv::circle(bgr, cv::Point(grasps[i].col, grasps[i].row), 2, colour, cv::FILLED);
  }
  cv::Mat q8(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      q8.at<uint8_t>(y, x) = uint8_t(std::clamp(q_map.data[size_t(y) * size_t(w) + size_t(x)], 0.0f, 1.0f) * 255.0f);
  cv::Mat qc;
  cv::applyColorMap(q8, qc, cv::COLORMAP_VIRIDIS);
  cv::Mat out;
  cv::hconcat(bgr, qc, out);
  return out;
}

}  // namespace grconv
