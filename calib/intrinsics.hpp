#pragma once
// Camera intrinsics from chessboard views: corner detection (findChessboardCorners + cornerSubPix) and
// cv::calibrateCamera, with the reprojection error reported.
#include <opencv2/core.hpp>

#include <optional>
#include <vector>

#include "calib/camera.hpp"

namespace grconv::calib {

struct Chessboard {
  int cols = 9, rows = 6;  // inner corners per row and per column
  double square = 0.025;   // m, side of one square
  void validate() const;   // throws grconv::Error for fewer than 2×2 corners or a non-positive square
};

// Board-frame corner positions (z = 0, metres), row by row, as OpenCV orders detected corners.
std::vector<cv::Point3f> board_points(const Chessboard& board);

// Corners in an 8-bit grey or BGR image, refined to sub-pixel; nullopt when the board is not found whole.
std::optional<std::vector<cv::Point2f>> detect_chessboard(const cv::Mat& image, const Chessboard& board);

struct IntrinsicsOptions {
  bool fix_aspect_ratio = false;
  bool zero_tangential = true;  // D4xx-style cameras: tangential terms are noise
  bool fix_k3 = true;           // k3 over-fits with few views
};

struct IntrinsicsResult {
  CameraIntrinsics camera;
  double rms_px = 0;                // RMS reprojection error over all corners
  std::vector<double> view_rms_px;  // per view
  int views = 0;
};

// Needs at least 3 views with the board's full corner count each; throws grconv::Error otherwise.
IntrinsicsResult calibrate_intrinsics(const std::vector<std::vector<cv::Point2f>>& corners, const Chessboard& board,
                                      cv::Size image_size, const IntrinsicsOptions& options = {});

}  // namespace grconv::calib
