#pragma once
// Depth registered to colour for cameras whose depth stream is not aligned (a RealSense D4xx's Z16 video node):
// every depth pixel is deprojected with the depth camera's intrinsics, moved into the colour camera's frame by
// the extrinsics, and projected with the colour intrinsics (with their distortion); where several land on one
// colour pixel the nearest wins (occlusion), and colour pixels no depth pixel reaches are 0 (no depth).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "calib/camera.hpp"

namespace grconv::camera {

struct DepthToColour {
  calib::CameraIntrinsics depth, colour;
  Eigen::Isometry3d colour_T_depth = Eigen::Isometry3d::Identity();  // a point in depth's frame → colour's
  double depth_scale = 0.001;                                        // metres per Z16 unit
};

// depth: CV_16UC1 (units of depth_scale, 0 = none) or CV_32FC1 (metres), of the depth intrinsics' size.
// aligned: CV_32FC1 metres of the colour intrinsics' size (its buffer reused). Throws grconv::Error on a size or
// type that does not match.
void align_depth_to_colour(const cv::Mat& depth, const DepthToColour& calibration, cv::Mat& aligned);

}  // namespace grconv::camera
