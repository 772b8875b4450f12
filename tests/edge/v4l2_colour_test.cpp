// A V4L2 colour node's buffers to RGB (drivers/camera/v4l2_colour.hpp) without a device: what a camera sends
// converts, and an empty or short buffer, a cut-short JPEG or one of another size is a named corrupt frame,
// never an exception.
#include <gtest/gtest.h>

#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "drivers/camera/v4l2_colour.hpp"
#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::camera {
namespace {

std::vector<uint8_t> jpeg_of(int w, int h) {
  cv::Mat bgr(h, w, CV_8UC3);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(uint8_t(c), uint8_t(r), 200);
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(".jpg", bgr, bytes));
  return bytes;
}

TEST(V4l2Colour, GoodBuffersConvertToRgbOfTheStreamSize) {
  cv::Mat rgb, bgr;
  std::vector<uint8_t> jpeg = jpeg_of(64, 48);
  EXPECT_EQ(v4l2_colour_to_rgb({kFourccMjpeg, 64, 48, 0}, jpeg.data(), jpeg.size(), rgb, bgr), "");
  EXPECT_EQ(rgb.cols, 64);
  EXPECT_EQ(rgb.rows, 48);
  EXPECT_NEAR(rgb.at<cv::Vec3b>(10, 20)[2], 20, 8) << "B of the BGR JPEG is the third channel of RGB";
  jpeg.resize(jpeg.size() + 100, 0);  // drivers that pad the buffer with zeros
  EXPECT_EQ(v4l2_colour_to_rgb({kFourccMjpeg, 64, 48, 0}, jpeg.data(), jpeg.size(), rgb, bgr), "");
  const std::vector<uint8_t> yuyv(64 * 48 * 2, 128);
  EXPECT_EQ(v4l2_colour_to_rgb({kFourccYuyv, 64, 48, 0}, yuyv.data(), yuyv.size(), rgb, bgr), "");
  EXPECT_EQ(rgb.size(), cv::Size(64, 48));
}

TEST(V4l2Colour, EmptyShortTruncatedAndMisSizedBuffersAreNamedCorruptFrames) {
  cv::Mat rgb, bgr;
  const std::vector<uint8_t> jpeg = jpeg_of(64, 48);
  EXPECT_NE(v4l2_colour_to_rgb({kFourccMjpeg, 64, 48, 0}, jpeg.data(), 0, rgb, bgr).find("empty frame"),
            std::string::npos);
  EXPECT_NE(v4l2_colour_to_rgb({kFourccYuyv, 64, 48, 0}, jpeg.data(), 0, rgb, bgr).find("empty frame"),
            std::string::npos);
  const std::vector<uint8_t> yuyv(64 * 48 * 2 - 1, 128);
  EXPECT_NE(v4l2_colour_to_rgb({kFourccYuyv, 64, 48, 0}, yuyv.data(), yuyv.size(), rgb, bgr).find("short frame"),
            std::string::npos);
  EXPECT_NE(v4l2_colour_to_rgb({kFourccRgb24, 64, 48, 0}, yuyv.data(), yuyv.size(), rgb, bgr).find("short frame"),
            std::string::npos);
  // Half a JPEG decodes to a full-size image with grey rows: the missing end marker is what tells.
  EXPECT_NE(v4l2_colour_to_rgb({kFourccMjpeg, 64, 48, 0}, jpeg.data(), jpeg.size() / 2, rgb, bgr).find("cut short"),
            std::string::npos);
  EXPECT_EQ(jpeg_end(jpeg.data(), jpeg.size() / 2), 0u);
  EXPECT_EQ(jpeg_end(jpeg.data(), jpeg.size()), jpeg.size());
  EXPECT_NE(
      v4l2_colour_to_rgb({kFourccMjpeg, 640, 480, 0}, jpeg.data(), jpeg.size(), rgb, bgr).find("decodes to 64x48"),
      std::string::npos);
  std::vector<uint8_t> garbage = {0xFF, 0xD8, 1, 2, 3, 4, 5, 0xFF, 0xD9};  // markers, nothing between
  EXPECT_NE(v4l2_colour_to_rgb({kFourccMjpeg, 64, 48, 0}, garbage.data(), garbage.size(), rgb, bgr), "");
  EXPECT_NE(v4l2_colour_to_rgb({kFourccZ16, 64, 48, 0}, yuyv.data(), yuyv.size(), rgb, bgr).find("not a colour format"),
            std::string::npos);
}

}  // namespace
}  // namespace grconv::camera
