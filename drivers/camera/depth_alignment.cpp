#include "drivers/camera/depth_alignment.hpp"

#include <cmath>

#include "model/base/error.hpp"

namespace grconv::camera {

void align_depth_to_colour(const cv::Mat& depth, const DepthToColour& c, cv::Mat& aligned) {
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1)
    throw Error("depth alignment: depth must be 16-bit units or float32 metres");
  if (depth.cols != c.depth.width || depth.rows != c.depth.height)
    throw Error("depth alignment: depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                ", the calibration's depth camera " + std::to_string(c.depth.width) + "x" +
                std::to_string(c.depth.height));
  if (c.depth.has_distortion()) throw Error("depth alignment: a depth camera with lens distortion is not supported");
  aligned.create(c.colour.height, c.colour.width, CV_32FC1);
  aligned.setTo(0.f);
  const Eigen::Matrix3d R = c.colour_T_depth.linear();
  const Eigen::Vector3d t = c.colour_T_depth.translation();
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth.type() == CV_16UC1 ? depth.at<uint16_t>(v, u) * c.depth_scale : depth.at<float>(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p_depth((u - c.depth.cx) / c.depth.fx * z, (v - c.depth.cy) / c.depth.fy * z, z);
      const Eigen::Vector3d p = R * p_depth + t;
      if (!(p.z() > 0)) continue;
      const Eigen::Vector2d px = calib::project(c.colour, p);
      const int cu = int(std::lround(px.x())), cv_ = int(std::lround(px.y()));
      if (cu < 0 || cv_ < 0 || cu >= aligned.cols || cv_ >= aligned.rows) continue;
      float& out = aligned.at<float>(cv_, cu);
      if (out == 0.f || float(p.z()) < out) out = float(p.z());  // the nearest surface hides the ones behind
    }
  }
}

}  // namespace grconv::camera
