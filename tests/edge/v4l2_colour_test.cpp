// A V4L2 colour node's buffers as RGB (drivers/camera/v4l2_colour.hpp), without a device: each pixel format
// converts what the driver filled, and a buffer that cannot hold a frame is refused with the reason instead of
// reaching OpenCV (whose asserts would end capture). Cases found by fuzz/fuzz_v4l2_frames.cpp included.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "drivers/camera/v4l2_colour.hpp"
#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::testing {
namespace {

using camera::v4l2_colour_to_rgb;

TEST(V4l2Colour, Rgb24AndBgr24ConvertPixelForPixelWithRowPadding) {
  const int w = 3, h = 2;
  const uint32_t line = w * 3 + 2;  // two bytes of padding after each row
  std::vector<uint8_t> buffer(line * h, 0xee);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w * 3; ++c) buffer[r * line + c] = uint8_t(10 * r + c);
  cv::Mat bgr, rgb;
  ASSERT_EQ(v4l2_colour_to_rgb(camera::kFourccRgb24, buffer.data(), buffer.size(), w, h, line, bgr, rgb), "");
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(1, 2), cv::Vec3b(16, 17, 18));
  ASSERT_EQ(v4l2_colour_to_rgb(camera::kFourccBgr24, buffer.data(), buffer.size(), w, h, line, bgr, rgb), "");
  EXPECT_EQ(rgb.at<cv::Vec3b>(1, 2), cv::Vec3b(18, 17, 16));
}

TEST(V4l2Colour, YuyvGreyConvertsToGrey) {
  const int w = 4, h = 2;
  const std::vector<uint8_t> buffer(w * h * 2, 128);  // Y U Y V all 128: mid grey, no chroma
  cv::Mat bgr, rgb;
  ASSERT_EQ(v4l2_colour_to_rgb(camera::kFourccYuyv, buffer.data(), buffer.size(), w, h, 0, bgr, rgb), "");
  ASSERT_EQ(rgb.size(), cv::Size(w, h));
  const cv::Vec3b p = rgb.at<cv::Vec3b>(1, 3);
  EXPECT_NEAR(p[0], 128, 2);
  EXPECT_EQ(p[0], p[1]);
  EXPECT_EQ(p[1], p[2]);
}

TEST(V4l2Colour, MjpegDecodesToTheJpegsImage) {
  const cv::Mat red(8, 16, CV_8UC3, cv::Scalar(0, 0, 255));  // BGR
  std::vector<uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", red, jpeg));
  cv::Mat bgr, rgb;
  ASSERT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, jpeg.data(), jpeg.size(), 16, 8, 0, bgr, rgb), "");
  ASSERT_EQ(rgb.size(), cv::Size(16, 8));
  EXPECT_GT(rgb.at<cv::Vec3b>(4, 8)[0], 240);  // R first
  EXPECT_LT(rgb.at<cv::Vec3b>(4, 8)[2], 16);
}

// fuzz_v4l2_frames: an empty MJPEG buffer (bytesused 0, as a driver hands back after a USB hiccup) reached
// cv::imdecode, which asserts on an empty matrix.
TEST(V4l2Colour, EmptyMjpegBufferIsAShortFrameNotAnOpenCvAssert) {
  cv::Mat bgr, rgb;
  const uint8_t byte = 0;
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, &byte, 0, 640, 480, 0, bgr, rgb), "short frame (0 bytes)");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, nullptr, 0, 640, 480, 0, bgr, rgb), "short frame (0 bytes)");
  const std::vector<uint8_t> not_jpeg(100, 0x5a);
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, not_jpeg.data(), not_jpeg.size(), 640, 480, 0, bgr, rgb),
            "MJPEG frame does not start with a JPEG marker");
}

// cv::imdecode decodes any format it knows and allocates the size its header claims: only a JPEG whose frame
// header gives the stream's size is decoded (a PNG, or a JPEG claiming 30000x30000, costs nothing).
TEST(V4l2Colour, MjpegFrameOfAnotherSizeOrFormatIsRefusedBeforeDecoding) {
  const cv::Mat grey(8, 16, CV_8UC3, cv::Scalar(90, 90, 90));
  std::vector<uint8_t> jpeg, png;
  ASSERT_TRUE(cv::imencode(".jpg", grey, jpeg));
  ASSERT_TRUE(cv::imencode(".png", grey, png));
  cv::Mat bgr, rgb;
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, jpeg.data(), jpeg.size(), 640, 480, 0, bgr, rgb),
            "MJPEG frame is 16x8, the stream is 640x480");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, png.data(), png.size(), 16, 8, 0, bgr, rgb),
            "MJPEG frame does not start with a JPEG marker");
  // The frame header's size bytes rewritten to 30000x30000.
  std::vector<uint8_t> huge = jpeg;
  size_t at = 2;
  while (at + 9 < huge.size() && !(huge[at] == 0xff && huge[at + 1] >= 0xc0 && huge[at + 1] <= 0xc2))
    at += 2 + (size_t(huge[at + 2]) << 8 | huge[at + 3]);
  ASSERT_LT(at + 9, huge.size());
  huge[at + 5] = huge[at + 7] = 30000 >> 8;
  huge[at + 6] = huge[at + 8] = 30000 & 0xff;
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccMjpeg, huge.data(), huge.size(), 16, 8, 0, bgr, rgb),
            "MJPEG frame is 30000x30000, the stream is 16x8");
  EXPECT_TRUE(rgb.empty());
}

// A row stride shorter than a row, a YUYV frame of odd width (its pixels come in pairs) or a buffer short of the
// frame would have OpenCV assert or read beyond the buffer: each is refused with why.
TEST(V4l2Colour, BuffersThatCannotHoldTheFrameAreRefusedWithWhy) {
  cv::Mat bgr, rgb;
  const std::vector<uint8_t> buffer(64 * 48 * 3, 0);
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccYuyv, buffer.data(), buffer.size(), 5, 4, 0, bgr, rgb),
            "YUYV frame of odd width 5");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccYuyv, buffer.data(), buffer.size(), 8, 4, 15, bgr, rgb),
            "row stride 15 is shorter than a row of 16 bytes");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccRgb24, buffer.data(), buffer.size(), 8, 4, 23, bgr, rgb),
            "row stride 23 is shorter than a row of 24 bytes");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccRgb24, buffer.data(), 95, 8, 4, 0, bgr, rgb), "short frame (95 bytes)");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccYuyv, buffer.data(), buffer.size(), 0, 4, 0, bgr, rgb), "no frame size");
  EXPECT_EQ(v4l2_colour_to_rgb(camera::kFourccZ16, buffer.data(), buffer.size(), 8, 4, 0, bgr, rgb),
            "pixel format Z16  is not a colour format");
  EXPECT_TRUE(rgb.empty());  // nothing converted
}

}  // namespace
}  // namespace grconv::testing
