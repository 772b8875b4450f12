// DepthInpainter against its oracle, cv::inpaint(…, INPAINT_NS), bit for bit: random masks of several densities,
// single holes, holes on the border, big holes, odd and even sizes, radii; and no allocation once warm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "common/allocation_count.hpp"
#include "model/base/error.hpp"
#include "model/runtime/preprocess/depth_inpainter.hpp"
#include "model/runtime/preprocess/preprocess.hpp"

namespace grconv {
namespace {

// Number of pixels whose bits differ between a and b (same size and type expected).
long differing_pixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return -1;
  long n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) n += std::memcmp(a.ptr<float>(y) + x, b.ptr<float>(y) + x, 4) != 0;
  return n;
}

cv::Mat random_depth(std::mt19937& rng, int rows, int cols) {
  cv::Mat d(rows, cols, CV_32FC1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) d.at<float>(y, x) = 0.3f + 0.5f * u(rng) * u(rng);
  return d;
}

void expect_same_as_opencv(DepthInpainter& inpainter, const cv::Mat& src, const cv::Mat& mask, double radius,
                           const std::string& what) {
  cv::Mat expected, got;
  cv::inpaint(src, mask, expected, radius, cv::INPAINT_NS);
  inpainter.inpaint(src, mask, got, radius);
  ASSERT_EQ(got.type(), CV_32FC1) << what;
  EXPECT_EQ(differing_pixels(expected, got), 0) << what << " (" << src.rows << "x" << src.cols << ")";
}

TEST(DepthInpainter, RandomMasksMatchOpenCvBitForBit) {
  std::mt19937 rng(17);
  DepthInpainter inpainter;  // one instance across sizes: resizing between calls must not leave stale state
  const int sizes[][2] = {{5, 5}, {7, 12}, {31, 17}, {64, 64}, {97, 55}, {226, 226}};
  for (const auto& sz : sizes) {
    for (double density : {0.02, 0.1, 0.3, 0.6, 0.9}) {
      const cv::Mat src = random_depth(rng, sz[0], sz[1]);
      cv::Mat mask(sz[0], sz[1], CV_8UC1);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (int y = 0; y < sz[0]; ++y)
        for (int x = 0; x < sz[1]; ++x) mask.at<uint8_t>(y, x) = u(rng) < density ? uint8_t(1 + rng() % 255) : 0;
      expect_same_as_opencv(inpainter, src, mask, 1.0, "density " + std::to_string(density));
    }
  }
}

TEST(DepthInpainter, SingleBorderAndBigHolesMatchOpenCv) {
  std::mt19937 rng(5);
  DepthInpainter inpainter;
  for (const auto& [rows, cols] : {std::pair{9, 9}, std::pair{40, 33}, std::pair{226, 226}}) {
    const cv::Mat src = random_depth(rng, rows, cols);
    const cv::Point corners[] = {{0, 0}, {cols - 1, 0}, {0, rows - 1}, {cols - 1, rows - 1}, {cols / 2, rows / 2}};
    for (const cv::Point& p : corners) {  // single pixels, at the corners and in the middle
      cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8UC1);
      mask.at<uint8_t>(p) = 1;
      expect_same_as_opencv(inpainter, src, mask, 1.0, "single hole");
    }
    cv::Mat edges = cv::Mat::zeros(rows, cols, CV_8UC1);  // whole border rows/columns missing
    edges.row(0).setTo(1);
    edges.col(cols - 1).setTo(1);
    expect_same_as_opencv(inpainter, src, edges, 1.0, "border rows");
    cv::Mat big = cv::Mat::zeros(rows, cols, CV_8UC1);
    cv::circle(big, {cols / 3, rows / 2}, std::max(rows, cols) / 3, cv::Scalar(255), cv::FILLED);
    expect_same_as_opencv(inpainter, src, big, 1.0, "big hole");
    cv::Mat all_but_one = cv::Mat::ones(rows, cols, CV_8UC1);
    all_but_one.at<uint8_t>(rows / 2, 1) = 0;
    expect_same_as_opencv(inpainter, src, all_but_one, 1.0, "one known pixel");
    for (double radius : {0.4, 2.0, 3.6}) expect_same_as_opencv(inpainter, src, big, radius, "radius");
  }
}

TEST(DepthInpainter, EmptyMaskCopiesAndBadInputIsRefused) {
  DepthInpainter inpainter;
  const cv::Mat src(6, 8, CV_32FC1, cv::Scalar(0.5)), none = cv::Mat::zeros(6, 8, CV_8UC1);
  cv::Mat out;
  inpainter.inpaint(src, none, out);
  EXPECT_EQ(differing_pixels(src, out), 0);
  EXPECT_THROW(inpainter.inpaint(cv::Mat(6, 8, CV_64FC1), none, out), Error);
  EXPECT_THROW(inpainter.inpaint(src, cv::Mat::zeros(5, 8, CV_8UC1), out), Error);
  cv::Mat alias = src.clone();
  EXPECT_THROW(inpainter.inpaint(alias, none, alias), Error);
}

// The preprocessing's own inpainting (0 and NaN marked missing, reflect-101 border, scaled) against the same
// steps around cv::inpaint.
TEST(DepthInpainter, PreprocessingInpaintMatchesOpenCvPath) {
  std::mt19937 rng(11);
  for (const auto& [rows, cols] : {std::pair{224, 224}, std::pair{51, 37}}) {
    cv::Mat depth = random_depth(rng, rows, cols);
    for (int k = 0; k < rows * cols / 15; ++k)
      depth.at<float>(int(rng() % unsigned(rows)), int(rng() % unsigned(cols))) = (k % 3) ? 0.0f : std::nanf("");
    depth(cv::Rect(0, rows / 3, cols / 4, rows / 5)).setTo(0.0f);
    cv::Mat got;
    inpaint_depth(depth, got);
    cv::Mat padded, result;
    cv::copyMakeBorder(depth, padded, 1, 1, 1, 1, cv::BORDER_REFLECT_101);
    cv::Mat mask(padded.size(), CV_8UC1);
    float scale = 0.0f;
    for (int y = 0; y < padded.rows; ++y)
      for (int x = 0; x < padded.cols; ++x) {
        float& v = padded.at<float>(y, x);
        if (std::isnan(v)) v = 0.0f;
        mask.at<uint8_t>(y, x) = v == 0.0f ? 1 : 0;
        scale = std::max(scale, std::fabs(v));
      }
    for (int y = 0; y < padded.rows; ++y)
      for (int x = 0; x < padded.cols; ++x) padded.at<float>(y, x) /= scale;
    cv::inpaint(padded, mask, result, 1.0, cv::INPAINT_NS);
    cv::Mat expected(rows, cols, CV_32FC1);
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x) expected.at<float>(y, x) = result.at<float>(y + 1, x + 1) * scale;
    EXPECT_EQ(differing_pixels(expected, got), 0) << rows << "x" << cols;
  }
}

TEST(DepthInpainter, WarmCallsAllocateNothing) {
  std::mt19937 rng(3);
  const cv::Mat src = random_depth(rng, 226, 226);
  cv::Mat mask = cv::Mat::zeros(226, 226, CV_8UC1), out;
  cv::circle(mask, {100, 90}, 30, cv::Scalar(1), cv::FILLED);
  for (int k = 0; k < 500; ++k) mask.at<uint8_t>(int(rng() % 226), int(rng() % 226)) = 1;
  DepthInpainter inpainter;
  inpainter.inpaint(src, mask, out);
  const long before = testing::allocation_count(), opencv_before = testing::opencv_allocation_count();
  for (int i = 0; i < 3; ++i) inpainter.inpaint(src, mask, out);
  EXPECT_EQ(testing::allocation_count() - before, 0);
  EXPECT_EQ(testing::opencv_allocation_count() - opencv_before, 0);
}

}  // namespace
}  // namespace grconv
