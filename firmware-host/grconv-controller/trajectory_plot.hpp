#pragma once
// The joint-trajectory plot of a controller run: per joint, the commanded and the measured position over
// time, with the stage changes marked. Drawn with OpenCV into a PNG.
#include <string>
#include <vector>

#include "calib/kinematics/arm_model.hpp"

namespace grconv::controller {

class TrajectoryPlot {
 public:
  explicit TrajectoryPlot(const kin::ArmModel& arm);
  void reserve(size_t samples);
  void add(double t, const kin::JointVector& command, const kin::JointVector& measured);
  void mark(double t, const std::string& stage);  // a stage change
  // Throws grconv::Error when nothing was recorded or the file cannot be written.
  void write_png(const std::string& path) const;

 private:
  kin::ArmModel arm_;
  std::vector<double> t_;
  std::vector<kin::JointVector> command_, measured_;
  std::vector<std::pair<double, std::string>> marks_;
};

}  // namespace grconv::controller
