#include "calib/intrinsics.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "model/base/error.hpp"

namespace grconv::calib {

void Chessboard::validate() const {
  if (cols < 2 || rows < 2) throw Error("chessboard: need at least 2×2 inner corners");
  if (!(square > 0.0) || !std::isfinite(square)) throw Error("chessboard: square size must be positive");
}

std::vector<cv::Point3f> board_points(const Chessboard& board) {
  board.validate();
  std::vector<cv::Point3f> pts;
  pts.reserve(static_cast<size_t>(board.cols * board.rows));
  for (int r = 0; r < board.rows; ++r)
    for (int c = 0; c < board.cols; ++c)
      pts.emplace_back(static_cast<float>(c * board.square), static_cast<float>(r * board.square), 0.0f);
  return pts;
}

std::optional<std::vector<cv::Point2f>> detect_chessboard(const cv::Mat& image, const Chessboard& board) {
  board.validate();
  if (image.empty()) throw Error("chessboard detection: empty image");
  if (image.depth() != CV_8U) throw Error("chessboard detection: image must be 8-bit");
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 1) grey = image;
  else throw Error("chessboard detection: image must have 1 or 3 channels");
  std::vector<cv::Point2f> corners;
  const cv::Size pattern(board.cols, board.rows);
  if (!cv::findChessboardCorners(grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return std::nullopt;
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

IntrinsicsResult calibrate_intrinsics(const std::vector<std::vector<cv::Point2f>>& corners, const Chessboard& board,
                                      cv::Size image_size, const IntrinsicsOptions& options) {
  const std::vector<cv::Point3f> model = board_points(board);
  if (corners.size() < 3) throw Error("intrinsics: need at least 3 board views, got " + std::to_string(corners.size()));
  if (image_size.width <= 0 || image_size.height <= 0) throw Error("intrinsics: image size must be positive");
  for (size_t i = 0; i < corners.size(); ++i) {
    if (corners[i].size() != model.size())
      throw Error("intrinsics: view " + std::to_string(i) + " has " + std::to_string(corners[i].size()) +
                  " corners, the board has " + std::to_string(model.size()));
  }
  const std::vector<std::vector<cv::Point3f>> object(corners.size(), model);
  int flags = 0;
  if (options.fix_aspect_ratio) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (options.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  IntrinsicsResult r;
  r.rms_px = cv::calibrateCamera(object, corners, image_size, k, dist, rvecs, tvecs, flags,
                                 cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  r.views = static_cast<int>(corners.size());
  r.camera.width = image_size.width;
  r.camera.height = image_size.height;
  r.camera.fx = k.at<double>(0, 0);
  r.camera.fy = k.at<double>(1, 1);
  r.camera.cx = k.at<double>(0, 2);
  r.camera.cy = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) r.camera.distortion[static_cast<size_t>(i)] = dist.at<double>(0, i);
  for (size_t v = 0; v < corners.size(); ++v) {
    std::vector<cv::Point2f> reprojected;
    cv::projectPoints(model, rvecs[v], tvecs[v], k, dist, reprojected);
    double sum = 0;
    for (size_t j = 0; j < model.size(); ++j) {
      const cv::Point2f d = reprojected[j] - corners[v][j];
      sum += d.x * d.x + d.y * d.y;
    }
    r.view_rms_px.push_back(std::sqrt(sum / static_cast<double>(model.size())));
  }
  r.camera.validate();
  return r;
}

}  // namespace grconv::calib
