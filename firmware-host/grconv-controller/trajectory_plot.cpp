#include "grconv-controller/trajectory_plot.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>

#include "model/base/error.hpp"

namespace grconv::controller {

TrajectoryPlot::TrajectoryPlot(const kin::ArmModel& arm) : arm_(arm) {}

void TrajectoryPlot::reserve(size_t samples) {
  t_.reserve(samples);
  command_.reserve(samples);
  measured_.reserve(samples);
}

void TrajectoryPlot::add(double t, const kin::JointVector& command, const kin::JointVector& measured) {
  t_.push_back(t);
  command_.push_back(command);
  measured_.push_back(measured);
}

void TrajectoryPlot::mark(double t, const std::string& stage) { marks_.emplace_back(t, stage); }

void TrajectoryPlot::write_png(const std::string& path) const {
  if (t_.size() < 2) throw Error("trajectory plot: fewer than two samples recorded");
  constexpr int kWidth = 1400, kPanel = 150, kLeft = 110, kRight = 20, kTop = 60, kBottom = 40;
  const int height = kTop + kin::kArmDof * kPanel + kBottom;
  cv::Mat img(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t0 = t_.front(), t1 = std::max(t_.back(), t0 + 1e-3);
  auto x_of = [&](double t) { return kLeft + static_cast<int>((t - t0) / (t1 - t0) * (kWidth - kLeft - kRight)); };
  const cv::Scalar grey(200, 200, 200), dark(60, 60, 60), measured_colour(180, 90, 20), command_colour(20, 140, 255),
      limit_colour(60, 60, 200);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, "joint trajectories: measured (blue), commanded (orange), limits (red)", {kLeft, 25}, font, 0.6,
              dark, 1, cv::LINE_AA);
  for (int j = 0; j < kin::kArmDof; ++j) {
    const int top = kTop + j * kPanel, bottom = top + kPanel - 20;
    double lo = 1e9, hi = -1e9;
    for (size_t k = 0; k < t_.size(); ++k) {
      lo = std::min({lo, command_[k][j], measured_[k][j]});
      hi = std::max({hi, command_[k][j], measured_[k][j]});
    }
    const double pad = std::max(0.05, 0.1 * (hi - lo));
    lo -= pad;
    hi += pad;
    auto y_of = [&](double v) { return bottom - static_cast<int>((v - lo) / (hi - lo) * (bottom - top)); };
    cv::rectangle(img, {kLeft, top}, {kWidth - kRight, bottom}, grey, 1);
    for (double limit : {arm_.joints[j].lower, arm_.joints[j].upper})
      if (limit > lo && limit < hi)
        cv::line(img, {kLeft, y_of(limit)}, {kWidth - kRight, y_of(limit)}, limit_colour, 1);
    char label[64];
    std::snprintf(label, sizeof label, "%s", arm_.joint_name(j).c_str());
    cv::putText(img, label, {8, (top + bottom) / 2}, font, 0.55, dark, 1, cv::LINE_AA);
    std::snprintf(label, sizeof label, "%.2f", hi);
    cv::putText(img, label, {kLeft - 50, top + 12}, font, 0.4, dark, 1, cv::LINE_AA);
    std::snprintf(label, sizeof label, "%.2f", lo);
    cv::putText(img, label, {kLeft - 50, bottom}, font, 0.4, dark, 1, cv::LINE_AA);
    for (size_t k = 1; k < t_.size(); ++k) {
      cv::line(img, {x_of(t_[k - 1]), y_of(command_[k - 1][j])}, {x_of(t_[k]), y_of(command_[k][j])}, command_colour, 2,
               cv::LINE_AA);
      cv::line(img, {x_of(t_[k - 1]), y_of(measured_[k - 1][j])}, {x_of(t_[k]), y_of(measured_[k][j])}, measured_colour,
               1, cv::LINE_AA);
    }
  }
  // Stage changes: a vertical line through every panel, the name at the top (staggered to stay legible).
  int row = 0;
  for (const auto& [t, stage] : marks_) {
    const int x = x_of(t);
    cv::line(img, {x, kTop}, {x, kTop + kin::kArmDof * kPanel - 20}, grey, 1);
    cv::putText(img, stage, {std::min(x + 3, kWidth - 90), kTop - 8 - 14 * (row++ % 2)}, font, 0.4, dark, 1,
                cv::LINE_AA);
  }
  char axis[64];
  std::snprintf(axis, sizeof axis, "time (s): %.1f ... %.1f", t0, t1);
  cv::putText(img, axis, {kLeft, height - 12}, font, 0.5, dark, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw Error(path + ": cannot write the trajectory plot");
}

}  // namespace grconv::controller
