#pragma once
// One camera frame as it enters the pipeline: colour and depth, pixel-aligned, same size.
#include <opencv2/core.hpp>

namespace grconv {

struct RgbdFrame {
  cv::Mat rgb;    // CV_8UC3, R,G,B channel order (PNG/imageio order, RealSense rgb8); may be empty for depth-only
  cv::Mat depth;  // CV_32FC1 metres; 0 or NaN = missing; may be empty for RGB-only
};

}  // namespace grconv
