// A V4L2 colour node's buffers to RGB (drivers/camera/v4l2_colour.hpp) without a device: what a camera sends
// converts, and an empty or short buffer, a cut-short JPEG or one of another size is a named corrupt frame,
// never an exception.
#include <gtest/gtest.h>

#include <string>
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
  EXPECT_EQ(v4l2_colour_to_rgb({kFourccMjpeg, 640, 480, 0}, jpeg.data(), jpeg.size(), rgb, bgr),
            "MJPEG frame is 64x48, the stream is 640x480");
  std::vector<uint8_t> garbage = {0xFF, 0xD8, 1, 2, 3, 4, 5, 0xFF, 0xD9};  // markers, nothing between
  EXPECT_NE(v4l2_colour_to_rgb({kFourccMjpeg, 64, 48, 0}, garbage.data(), garbage.size(), rgb, bgr), "");
  EXPECT_NE(v4l2_colour_to_rgb({kFourccZ16, 64, 48, 0}, yuyv.data(), yuyv.size(), rgb, bgr).find("not a colour format"),
            std::string::npos);
}

// cv::imdecode decodes any format it knows and allocates the size its header claims: only a JPEG whose frame
// header gives the stream's size is decoded (a PNG, or a JPEG claiming 30000x30000, costs nothing). Found by
// fuzz/fuzz_v4l2_frames.cpp.
TEST(V4l2Colour, MjpegFrameOfAnotherSizeOrFormatIsRefusedBeforeDecoding) {
  const cv::Mat grey(8, 16, CV_8UC3, cv::Scalar(90, 90, 90));
  std::vector<uint8_t> jpeg, png;
  ASSERT_TRUE(cv::imencode(".jpg", grey, jpeg));
  ASSERT_TRUE(cv::imencode(".png", grey, png));
  cv::Mat bgr, rgb;
  const V4l2ColourFormat vga{kFourccMjpeg, 640, 480, 0}, small{kFourccMjpeg, 16, 8, 0};
  EXPECT_EQ(v4l2_colour_to_rgb(vga, jpeg.data(), jpeg.size(), rgb, bgr), "MJPEG frame is 16x8, the stream is 640x480");
  EXPECT_EQ(v4l2_colour_to_rgb(small, png.data(), png.size(), rgb, bgr),
            "MJPEG frame does not start with a JPEG marker");
  // The frame header's size bytes rewritten to 30000x30000.
  std::vector<uint8_t> huge = jpeg;
  size_t at = 2;
  while (at + 9 < huge.size() && !(huge[at] == 0xff && huge[at + 1] >= 0xc0 && huge[at + 1] <= 0xc2))
    at += 2 + (size_t(huge[at + 2]) << 8 | huge[at + 3]);
  ASSERT_LT(at + 9, huge.size());
  huge[at + 5] = huge[at + 7] = 30000 >> 8;
  huge[at + 6] = huge[at + 8] = 30000 & 0xff;
  EXPECT_EQ(v4l2_colour_to_rgb(small, huge.data(), huge.size(), rgb, bgr),
            "MJPEG frame is 30000x30000, the stream is 16x8");
  EXPECT_TRUE(rgb.empty());
}

// A YUYV frame of odd width (its pixels come in pairs) or a row stride shorter than a row would have OpenCV
// assert or read beyond the buffer: each is refused with why.
TEST(V4l2Colour, OddYuyvWidthsAndShortStridesAreRefusedWithWhy) {
  cv::Mat bgr, rgb;
  const std::vector<uint8_t> buffer(64 * 48 * 3, 0);
  EXPECT_EQ(v4l2_colour_to_rgb({kFourccYuyv, 5, 4, 0}, buffer.data(), buffer.size(), rgb, bgr),
            "YUYV frame of odd width 5");
  EXPECT_NE(
      v4l2_colour_to_rgb({kFourccYuyv, 8, 4, 15}, buffer.data(), buffer.size(), rgb, bgr).find("shorter than a row"),
      std::string::npos);
  EXPECT_NE(
      v4l2_colour_to_rgb({kFourccRgb24, 8, 4, 23}, buffer.data(), buffer.size(), rgb, bgr).find("shorter than a row"),
      std::string::npos);
  EXPECT_TRUE(rgb.empty());  // nothing converted
}

}  // namespace
}  // namespace grconv::camera
