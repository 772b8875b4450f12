#include "model/tools/train/training_samples.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "model/base/error.hpp"

namespace grconv::train {
namespace {

void rotate_image(const cv::Mat& in, const cv::Mat& map, cv::Mat& out) {
  if (in.empty()) {
    out.release();
    return;
  }
  cv::warpAffine(in, out, map, in.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT);
}

}  // namespace

void rotate_frame(const RgbdFrame& in, int quarter_turns, double cr, double cc, RgbdFrame& out) {
  const int q = ((quarter_turns % 4) + 4) % 4;
  static constexpr int kCos[4] = {1, 0, -1, 0}, kSin[4] = {0, 1, 0, -1};
  const double c = kCos[q], s = kSin[q];
  // Destination (x', y') → source (x, y) for an anticlockwise on-screen rotation (y down), the inverse of
  // the reference's rectangle rotation (row' = c·(r−cr) − s·(col−cc) + cr, col' = s·(r−cr) + c·(col−cc) + cc).
  const cv::Mat map = (cv::Mat_<double>(2, 3) << c, -s, cc - c * cc + s * cr, s, c, cr - s * cc - c * cr);
  rotate_image(in.rgb, map, out.rgb);
  rotate_image(in.depth, map, out.depth);
}

SampleMaker::SampleMaker(const GraspDataset& dataset, InputMode mode, double width_norm)
    : dataset_(dataset), preprocessor_(PreprocessOptions{mode, dataset.output_size()}), width_norm_(width_norm) {
  if (!(width_norm > 0)) throw Error("training: width normalisation must be positive");
}

void SampleMaker::make(size_t index, const Augmentation& aug, Tensor& input, GraspTargets& targets,
                       GraspRectangles& gt) {
  if (!(aug.zoom > 0 && aug.zoom <= 1)) throw Error("training: zoom factor must be in (0, 1]");
  Example ex = dataset_.load(index);
  const int s = dataset_.output_size();
  const double half = double(s / 2);  // S//2
  const RgbdFrame* frame = &ex.frame;
  gt = ex.gt;
  if (aug.quarter_turns % 4 != 0) {
    const double angle = aug.quarter_turns * std::numbers::pi / 2;
    if (dataset_.kind() == DatasetKind::cornell) {
      // Rotate about the ground truth's centre in frame pixels, then back into the crop (offset).
      offset_rectangles(gt, ex.crop.top, ex.crop.left);
      const PixelIndex c = rectangles_center(gt);
      rotate_rectangles(gt, angle, double(c.row), double(c.col));
      offset_rectangles(gt, -ex.crop.top, -ex.crop.left);
      rotate_frame(ex.frame, aug.quarter_turns, double(c.row), double(c.col), rotated_);
    } else {
      rotate_rectangles(gt, angle, half, half);
      rotate_frame(ex.frame, aug.quarter_turns, (ex.frame.depth.rows - 1) / 2.0, (ex.frame.depth.cols - 1) / 2.0,
                   rotated_);
    }
    frame = &rotated_;
  }
  CropWindow window = ex.crop;
  if (aug.zoom < 1) {
    const int margin = int(double(window.size) * (1 - aug.zoom)) / 2;  // Image.zoom: int(H·(1−f)) // 2
    window = {window.top + margin, window.left + margin, window.size - 2 * margin};
    zoom_rectangles(gt, aug.zoom, half, half);
  }
  preprocessor_.run(*frame, window, input);
  // GraspDatasetBase targets: pos, cos 2θ, sin 2θ, clip(length, 0, norm) / norm (angle 0 outside: cos 1, sin 0).
  draw_grasp_maps(gt, s, s, targets.pos, angle_, length_);
  targets.cos = Tensor({s, s});
  targets.sin = Tensor({s, s});
  targets.width = Tensor({s, s});
  for (size_t i = 0; i < angle_.data.size(); ++i) {
    const double a = angle_.data[i];
    targets.cos.data[i] = float(std::cos(2 * a));
    targets.sin.data[i] = float(std::sin(2 * a));
    targets.width.data[i] = float(std::clamp(double(length_.data[i]), 0.0, width_norm_) / width_norm_);
  }
}

}  // namespace grconv::train
