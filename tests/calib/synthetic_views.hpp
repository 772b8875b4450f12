#pragma once
// Synthetic chessboard views of a known camera for the calibration tests: random board poses, projected
// corners (cv::projectPoints) and rendered 8-bit images.
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <numbers>
#include <random>

#include "calib/camera.hpp"
#include "calib/intrinsics.hpp"

namespace grconv::calib::synthetic {

inline constexpr double kDeg = std::numbers::pi / 180.0;

inline CameraIntrinsics truth_camera() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 615.0;
  k.fy = 612.0;
  k.cx = 322.5;
  k.cy = 237.0;
  k.distortion = {-0.04, 0.02, 0.0, 0.0, 0.0};
  return k;
}

inline cv::Matx33d camera_matrix(const CameraIntrinsics& k) { return {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1}; }

// A board pose in front of the camera: 0.45–0.8 m away, tilted up to ±35°, all corners inside the image.
inline bool random_board_view(const CameraIntrinsics& k, const Chessboard& board, std::mt19937_64& rng, cv::Vec3d& rvec,
                              cv::Vec3d& tvec, std::vector<cv::Point2f>& pixels) {
  std::uniform_real_distribution<double> tilt(-35 * kDeg, 35 * kDeg), spin(-std::numbers::pi, std::numbers::pi),
      dist(0.45, 0.8), off(-0.12, 0.12);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(spin(rng), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  const Eigen::Vector3d centre_board(0.5 * (board.cols - 1) * board.square, 0.5 * (board.rows - 1) * board.square, 0);
  const Eigen::Vector3d t = Eigen::Vector3d(off(rng), off(rng), dist(rng)) - r * centre_board;
  const Eigen::AngleAxisd aa(r);
  const Eigen::Vector3d rv = aa.axis() * aa.angle();
  rvec = cv::Vec3d(rv.x(), rv.y(), rv.z());
  tvec = cv::Vec3d(t.x(), t.y(), t.z());
  cv::projectPoints(board_points(board), rvec, tvec, camera_matrix(k), cv::Mat(k.distortion), pixels);
  for (const auto& p : pixels)
    if (p.x < 5 || p.y < 5 || p.x > k.width - 6 || p.y > k.height - 6) return false;
  return true;
}

// Renders a board view into an 8-bit image: a texture with one square of white margin, warped by the
// board-plane homography, blurred and noisy. Squares' edges sit on texture pixel boundaries.
inline cv::Mat render_board(const CameraIntrinsics& k, const Chessboard& board, const cv::Vec3d& rvec,
                            const cv::Vec3d& tvec) {
  constexpr int kPxPerSquare = 40;
  const double ppm = kPxPerSquare / board.square;
  const int margin_px = 2 * kPxPerSquare;  // the first inner corner is 2 squares (1 margin + 1 square) in
  const int tw = (board.cols + 3) * kPxPerSquare, th = (board.rows + 3) * kPxPerSquare;
  cv::Mat texture(th, tw, CV_8U, cv::Scalar(255));
  for (int y = 0; y < th; ++y) {
    for (int x = 0; x < tw; ++x) {
      const int sx = (x - kPxPerSquare) / kPxPerSquare, sy = (y - kPxPerSquare) / kPxPerSquare;
      const bool inside = x >= kPxPerSquare && y >= kPxPerSquare && sx <= board.cols && sy <= board.rows;
      if (inside && (sx + sy) % 2 == 0) texture.at<uint8_t>(y, x) = 0;
    }
  }
  // Texture pixel centre (x, y) ↔ board point ((x + 0.5 − margin)/ppm, …): edges fall between pixels.
  cv::Matx33d board_from_tex(1 / ppm, 0, (0.5 - margin_px) / ppm, 0, 1 / ppm, (0.5 - margin_px) / ppm, 0, 0, 1);
  cv::Matx33d rot;
  cv::Rodrigues(rvec, rot);
  const cv::Matx33d rt(rot(0, 0), rot(0, 1), tvec[0], rot(1, 0), rot(1, 1), tvec[1], rot(2, 0), rot(2, 1), tvec[2]);
  const cv::Matx33d h = camera_matrix(k) * rt * board_from_tex;
  cv::Mat image;
  cv::warpPerspective(texture, image, cv::Mat(h), cv::Size(k.width, k.height), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(120));
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.7);
  cv::Mat noise(image.size(), CV_16S);
  cv::randn(noise, 0, 2.0);
  cv::Mat out;
  image.convertTo(out, CV_16S);
  out += noise;
  out.convertTo(out, CV_8U);
  return out;
}

}  // namespace grconv::calib::synthetic
