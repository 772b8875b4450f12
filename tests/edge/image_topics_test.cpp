// The camera-topic decoding and colour/depth pairing (drivers/camera/image_topics.hpp) on hand-made messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "drivers/camera/image_topics.hpp"

namespace grconv::camera {
namespace {

constexpr int64_t kSecond = 1'000'000'000;
constexpr int64_t kPeriod = kSecond / 10;  // SourceOptions' default 10 Hz

struct Message {
  std::vector<uint8_t> bytes;
  std::string encoding, frame_id = "cam_optical";
  ImageView view;
};

Message colour_message(int64_t stamp, uint32_t w, uint32_t h, const std::string& encoding = "rgb8") {
  Message m;
  m.encoding = encoding;
  const uint32_t channels = encoding == "rgba8" ? 4 : 3;
  const uint32_t step = w * channels + 4;  // padded rows
  m.bytes.assign(size_t(step) * h, 0);
  for (uint32_t r = 0; r < h; ++r)
    for (uint32_t c = 0; c < w; ++c)
      for (uint32_t k = 0; k < channels; ++k) m.bytes[r * step + c * channels + k] = uint8_t(10 * k + r + c);
  m.view = ImageView{stamp, m.frame_id, w, h, step, m.encoding, false, m.bytes.data(), m.bytes.size()};
  return m;
}

Message depth_message(int64_t stamp, uint32_t w, uint32_t h, const std::string& encoding = "16UC1") {
  Message m;
  m.encoding = encoding;
  const uint32_t bpp = encoding == "32FC1" ? 4 : 2;
  m.bytes.assign(size_t(w) * h * bpp, 0);
  for (uint32_t i = 0; i < w * h; ++i) {
    if (bpp == 2) {
      const uint16_t mm = uint16_t(500 + i % 100);
      std::memcpy(&m.bytes[i * 2], &mm, 2);
    } else {
      const float metres = 0.5f + 0.001f * float(i % 100);
      std::memcpy(&m.bytes[i * 4], &metres, 4);
    }
  }
  m.view = ImageView{stamp, m.frame_id, w, h, w * bpp, m.encoding, false, m.bytes.data(), m.bytes.size()};
  return m;
}

struct Info {
  double k[9] = {300, 0, 159.5, 0, 310, 119.5, 0, 0, 1};
  double d[5] = {0.1, -0.01, 0.001, 0.002, 0};
  std::string model = "plumb_bob";
  CameraInfoView view(uint32_t w = 320, uint32_t h = 240) const {
    CameraInfoView v;
    v.width = w;
    v.height = h;
    v.distortion_model = model;
    v.d = d;
    v.d_count = 5;
    v.k = k;
    return v;
  }
};

TEST(ImageTopics, DefaultTopicsAreRealsenseCameras) {
  const ImageTopics t = default_image_topics("/camera/");
  EXPECT_EQ(t.colour, "/camera/color/image_raw");
  EXPECT_EQ(t.depth, "/camera/aligned_depth_to_color/image_raw");
  EXPECT_EQ(t.camera_info, "/camera/color/camera_info");
  EXPECT_EQ(default_image_topics("").colour, "/color/image_raw");
}

TEST(ImageTopics, ColourEncodingsDecodeToRgb) {
  for (const char* enc : {"rgb8", "bgr8", "rgba8"}) {
    const Message m = colour_message(1, 5, 3, enc);
    cv::Mat rgb;
    ASSERT_EQ(decode_colour_image(m.view, rgb), "") << enc;
    ASSERT_EQ(rgb.type(), CV_8UC3);
    const cv::Vec3b px = rgb.at<cv::Vec3b>(2, 4);  // channel k of the message holds 10k + r + c = 10k + 6
    const bool bgr = std::string(enc) == "bgr8";
    EXPECT_EQ(px[0], bgr ? 26 : 6) << enc;
    EXPECT_EQ(px[1], 16) << enc;
    EXPECT_EQ(px[2], bgr ? 6 : 26) << enc;
  }
  cv::Mat rgb;
  Message bad = colour_message(1, 5, 3, "rgb8");
  bad.encoding = "mono8";
  bad.view.encoding = bad.encoding;
  EXPECT_NE(decode_colour_image(bad.view, rgb).find("'mono8' is not supported"), std::string::npos);
  Message short_data = colour_message(1, 5, 3);
  short_data.view.size -= 20;
  EXPECT_NE(decode_colour_image(short_data.view, rgb).find("bytes"), std::string::npos);
}

TEST(ImageTopics, DepthEncodingsDecodeToMetres) {
  cv::Mat depth;
  ASSERT_EQ(decode_depth_image(depth_message(1, 20, 10, "16UC1").view, depth), "");
  ASSERT_EQ(depth.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(depth.at<float>(0, 7), 0.507f);
  ASSERT_EQ(decode_depth_image(depth_message(1, 20, 10, "32FC1").view, depth), "");
  EXPECT_FLOAT_EQ(depth.at<float>(0, 7), 0.507f);
  Message m = depth_message(1, 20, 10, "16UC1");
  m.encoding = "8UC1";
  m.view.encoding = m.encoding;
  EXPECT_NE(decode_depth_image(m.view, depth).find("'8UC1' is not supported"), std::string::npos);
}

TEST(ImageTopics, IntrinsicsFromCameraInfo) {
  Info info;
  calib::CameraIntrinsics k;
  ASSERT_EQ(intrinsics_from_camera_info(info.view(), k), "");
  EXPECT_EQ(k.width, 320);
  EXPECT_DOUBLE_EQ(k.fx, 300);
  EXPECT_DOUBLE_EQ(k.fy, 310);
  EXPECT_DOUBLE_EQ(k.cx, 159.5);
  EXPECT_DOUBLE_EQ(k.cy, 119.5);
  EXPECT_DOUBLE_EQ(k.distortion[0], 0.1);
  EXPECT_DOUBLE_EQ(k.distortion[3], 0.002);
  info.model = "fisheye_magic";
  EXPECT_NE(intrinsics_from_camera_info(info.view(), k).find("'fisheye_magic' is not supported"), std::string::npos);
  info.model = "equidistant";
  EXPECT_NE(intrinsics_from_camera_info(info.view(), k).find("D[0]"), std::string::npos);
  CameraInfoView binned = Info().view();
  binned.binning_x = 2;
  EXPECT_NE(intrinsics_from_camera_info(binned, k).find("binning"), std::string::npos);
}

class Pairer : public ::testing::Test {
 protected:
  RgbdPairer pairer{10, CropMode::centre, 224};
  Info info;
  Frame frame;
  void SetUp() override { pairer.on_camera_info(info.view()); }
};

TEST_F(Pairer, PairsWithinHalfAPeriodAndCarriesStampFrameAndIntrinsics) {
  pairer.on_colour(colour_message(10 * kSecond, 320, 240).view);
  EXPECT_FALSE(pairer.pair_ready());
  pairer.on_depth(depth_message(10 * kSecond + kPeriod / 3, 320, 240).view);
  ASSERT_TRUE(pairer.take_pair(frame));
  EXPECT_EQ(frame.capture_wall_ns, 10 * kSecond);
  EXPECT_EQ(frame.frame_id, "cam_optical");
  EXPECT_EQ(frame.image.rgb.cols, 320);
  EXPECT_EQ(frame.image.depth.rows, 240);
  EXPECT_DOUBLE_EQ(frame.intrinsics.fx, 300);
  EXPECT_EQ(frame.crop.size, 224);
  EXPECT_EQ(pairer.problems(), 0u);
  EXPECT_FALSE(pairer.take_pair(frame));
}

TEST_F(Pairer, FramesTooFarApartAreDroppedAsUnpairedNeverPaired) {
  pairer.on_colour(colour_message(10 * kSecond, 320, 240).view);
  pairer.on_depth(depth_message(10 * kSecond + kPeriod * 6 / 10, 320, 240).view);  // 0.6 period later
  EXPECT_FALSE(pairer.pair_ready());
  EXPECT_EQ(pairer.counts().unpaired, 1u) << "the colour frame can never pair now";
  EXPECT_NE(pairer.last_problem().find("colour"), std::string::npos);
  // The next colour frame pairs with that depth frame.
  pairer.on_colour(colour_message(10 * kSecond + kPeriod, 320, 240).view);
  ASSERT_TRUE(pairer.take_pair(frame));
  EXPECT_EQ(frame.capture_wall_ns, 10 * kSecond + kPeriod);
  // Two colour frames in a row: the first is dropped.
  pairer.on_colour(colour_message(10 * kSecond + 2 * kPeriod, 320, 240).view);
  pairer.on_colour(colour_message(10 * kSecond + 3 * kPeriod, 320, 240).view);
  EXPECT_EQ(pairer.counts().unpaired, 2u);
  pairer.on_depth(depth_message(10 * kSecond + 3 * kPeriod, 320, 240).view);
  ASSERT_TRUE(pairer.take_pair(frame));
  EXPECT_EQ(frame.capture_wall_ns, 10 * kSecond + 3 * kPeriod);
}

TEST_F(Pairer, OutOfOrderFramesAreDropped) {
  pairer.on_colour(colour_message(10 * kSecond, 320, 240).view);
  pairer.on_depth(depth_message(10 * kSecond, 320, 240).view);
  ASSERT_TRUE(pairer.take_pair(frame));
  pairer.on_colour(colour_message(10 * kSecond - kPeriod, 320, 240).view);
  pairer.on_depth(depth_message(10 * kSecond, 320, 240).view);
  EXPECT_EQ(pairer.counts().out_of_order, 2u);
  EXPECT_FALSE(pairer.pair_ready());
  EXPECT_NE(pairer.last_problem().find("out of order"), std::string::npos);
}

TEST_F(Pairer, WrongEncodingsSizesAndMissingCameraInfoAreRejectedWithAReason) {
  pairer.on_colour(colour_message(10 * kSecond, 320, 240, "rgb8").view);
  pairer.on_depth(depth_message(10 * kSecond, 320, 240).view);
  ASSERT_TRUE(pairer.take_pair(frame));  // the stream is 320x240 from now on

  pairer.on_colour(colour_message(11 * kSecond, 320, 240, "mono8").view);
  EXPECT_EQ(pairer.counts().rejected, 1u);
  EXPECT_NE(pairer.last_problem().find("'mono8'"), std::string::npos);

  pairer.on_colour(colour_message(12 * kSecond, 640, 480).view);
  EXPECT_EQ(pairer.counts().rejected, 2u);
  EXPECT_NE(pairer.last_problem().find("size changed from 320x240 to 640x480"), std::string::npos);

  pairer.on_depth(depth_message(13 * kSecond, 640, 480).view);
  EXPECT_EQ(pairer.counts().rejected, 3u);
  EXPECT_NE(pairer.last_problem().find("does not match colour 320x240"), std::string::npos);
  EXPECT_FALSE(pairer.pair_ready());

  RgbdPairer fresh(10, CropMode::centre, 224);  // no camera_info yet
  fresh.on_colour(colour_message(10 * kSecond, 320, 240).view);
  fresh.on_depth(depth_message(10 * kSecond, 320, 240).view);
  EXPECT_FALSE(fresh.pair_ready());
  EXPECT_NE(fresh.last_problem().find("no camera_info"), std::string::npos);
  RgbdPairer mismatch(10, CropMode::centre, 224);  // first pair: depth of another size
  mismatch.on_camera_info(info.view());
  mismatch.on_colour(colour_message(10 * kSecond, 320, 240).view);
  mismatch.on_depth(depth_message(10 * kSecond, 640, 480).view);
  EXPECT_FALSE(mismatch.pair_ready());
  EXPECT_NE(mismatch.last_problem().find("depth 640x480 does not match colour 320x240"), std::string::npos);
}

TEST_F(Pairer, NoAllocationOnceTheBuffersOfASizeExist) {
  const Message c0 = colour_message(0, 320, 240), d0 = depth_message(0, 320, 240);
  Frame frames[3];
  for (int i = 0; i < 30; ++i) {
    ImageView c = c0.view, d = d0.view;
    c.stamp_ns = d.stamp_ns = 10 * kSecond + i * kPeriod;
    pairer.on_colour(c);
    pairer.on_depth(d);
    ASSERT_TRUE(pairer.take_pair(frames[i % 3]));
  }
  // Buffers circulate between the pairer and the frames: after warm-up the set of buffers stays the same.
  std::vector<const uint8_t*> seen;
  for (int i = 30; i < 60; ++i) {
    ImageView c = c0.view, d = d0.view;
    c.stamp_ns = d.stamp_ns = 10 * kSecond + i * kPeriod;
    pairer.on_colour(c);
    pairer.on_depth(d);
    Frame& f = frames[i % 3];
    ASSERT_TRUE(pairer.take_pair(f));
    if (i < 45) {
      seen.push_back(f.image.rgb.data);
    } else {
      EXPECT_NE(std::find(seen.begin(), seen.end(), f.image.rgb.data), seen.end()) << "a new colour buffer at " << i;
    }
  }
}

TEST(ImageTopics, Rep117InfinitiesAndNaNAreMissingDepthAs16UC1Zeros) {
  // The same scene as 16UC1 millimetres (0 = no depth) and as 32FC1 metres with REP 117's +Inf (too far),
  // -Inf (too close) and NaN where the 16-bit image has 0: both decode to the same metres.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const uint32_t w = 8, h = 2;
  std::vector<uint16_t> mm(w * h);
  std::vector<float> metres(w * h);
  const float specials[3] = {kInf, -kInf, std::numeric_limits<float>::quiet_NaN()};
  for (uint32_t i = 0; i < w * h; ++i) {
    mm[i] = i % 3 == 0 ? 0 : uint16_t(600 + 7 * i);
    metres[i] = mm[i] == 0 ? specials[(i / 3) % 3] : float(mm[i]) * 0.001f;
  }
  ImageView v16{1, "cam", w, h, w * 2, "16UC1", false, reinterpret_cast<const uint8_t*>(mm.data()), mm.size() * 2};
  ImageView v32{
      1, "cam", w, h, w * 4, "32FC1", false, reinterpret_cast<const uint8_t*>(metres.data()), metres.size() * 4};
  cv::Mat d16, d32;
  ASSERT_EQ(decode_depth_image(v16, d16), "");
  ASSERT_EQ(decode_depth_image(v32, d32), "");
  for (uint32_t i = 0; i < w * h; ++i) {
    const float a = d16.at<float>(int(i / w), int(i % w)), b = d32.at<float>(int(i / w), int(i % w));
    EXPECT_TRUE(std::isfinite(b)) << i;
    EXPECT_EQ(a, b) << i;
  }
}

TEST(ImageTopics, ImagesOverTheSizeLimitOrNotCopiedAreRefusedWithTheReason) {
  cv::Mat rgb;
  const uint8_t byte = 0;
  ImageView big{1, "cam", 320, 240, 960, "rgb8", false, &byte, kMaxImageBytes + 1};
  EXPECT_NE(decode_colour_image(big, rgb).find("larger than the limit"), std::string::npos);
  ImageView not_copied{1, "cam", 320, 240, 960, "rgb8", false, nullptr, 960 * 240};  // a transport refused it
  EXPECT_NE(decode_colour_image(not_copied, rgb).find("larger than the limit"), std::string::npos);
  ImageView empty{1, "cam", 320, 240, 960, "rgb8", false, nullptr, 0};
  EXPECT_NE(decode_colour_image(empty, rgb).find("data has 0 bytes"), std::string::npos);
}

TEST(ImageTopics, FrameIdsAndStampsAreChecked) {
  EXPECT_EQ(frame_id_problem(""), "");
  EXPECT_EQ(frame_id_problem("camera_color_optical_frame"), "");
  EXPECT_EQ(frame_id_problem(std::string(128, 'a')), "");
  EXPECT_NE(frame_id_problem(std::string(129, 'a')).find("129 bytes, more than 128"), std::string::npos);
  EXPECT_NE(frame_id_problem(std::string("cam\0x", 5)).find("0x00 at 3"), std::string::npos);
  EXPECT_NE(frame_id_problem("cam\x01").find("0x01"), std::string::npos);
  EXPECT_NE(frame_id_problem("caf\xc3\xa9").find("0xc3"), std::string::npos);
  EXPECT_EQ(stamp_problem(0), "");
  EXPECT_EQ(stamp_problem(int64_t{INT32_MAX} * kSecond), "");
  EXPECT_NE(stamp_problem(-1).find("before 1970"), std::string::npos);
  // ROS 1's uint32 seconds past 2038: refused, never wrapped to a negative int32.
  EXPECT_NE(stamp_problem(4'000'000'000 * kSecond).find("does not fit int32"), std::string::npos);
}

// Feeds a pair stamped `stamp`, received at `received` (the receiver's clock); true when it paired.
bool feed_pair(RgbdPairer& p, int64_t stamp, int64_t received, const std::string& frame_id = "cam_optical") {
  Message c = colour_message(stamp, 320, 240), d = depth_message(stamp, 320, 240);
  c.frame_id = frame_id;
  c.view.frame_id = c.frame_id;
  c.view.received_ns = d.view.received_ns = received;
  p.on_colour(c.view);
  p.on_depth(d.view);
  Frame f;
  return p.take_pair(f);
}

TEST_F(Pairer, BadFrameIdsAndStampsAreRejectedWithTheReasonAndTheStreamGoesOn) {
  const int64_t t0 = 1'700'000'000 * kSecond;
  ASSERT_TRUE(feed_pair(pairer, t0, t0));
  EXPECT_FALSE(feed_pair(pairer, t0 + kPeriod, t0 + kPeriod, std::string(200, 'f')));
  EXPECT_NE(pairer.last_problem().find("more than 128"), std::string::npos) << pairer.last_problem();
  Message nul = colour_message(t0 + 2 * kPeriod, 320, 240);
  nul.frame_id.assign("cam\0era", 7);
  nul.view.frame_id = nul.frame_id;
  pairer.on_colour(nul.view);
  EXPECT_NE(pairer.last_problem().find("0x00"), std::string::npos) << pairer.last_problem();
  EXPECT_FALSE(feed_pair(pairer, 4'000'000'000 * kSecond, t0 + 3 * kPeriod));
  EXPECT_NE(pairer.last_problem().find("int32"), std::string::npos) << pairer.last_problem();
  EXPECT_GE(pairer.counts().rejected, 3u);
  EXPECT_TRUE(feed_pair(pairer, t0 + 4 * kPeriod, t0 + 4 * kPeriod)) << pairer.last_problem();
}

TEST_F(Pairer, OneFutureStampCostsThatFrameOnly) {
  const int64_t t0 = 1'700'000'000 * kSecond;
  ASSERT_TRUE(feed_pair(pairer, t0, t0));
  EXPECT_FALSE(feed_pair(pairer, t0 + 1'000'000 * kSecond, t0 + kPeriod));
  EXPECT_NE(pairer.last_problem().find("clock jump"), std::string::npos) << pairer.last_problem();
  for (int i = 2; i < 10; ++i)
    EXPECT_TRUE(feed_pair(pairer, t0 + i * kPeriod, t0 + i * kPeriod)) << i << ": " << pairer.last_problem();
  EXPECT_EQ(pairer.resyncs(), 0u);
}

TEST_F(Pairer, ACameraClockThatJumpsEitherWayIsFollowedAfterThreeFrames) {
  const int64_t t0 = 1'700'000'000 * kSecond;
  for (const int64_t jump : {-t0 + kSecond, 3600 * kSecond}) {  // a restart on the device clock; an hour ahead
    RgbdPairer p(10, CropMode::centre, 224);
    p.on_camera_info(info.view());
    int64_t now = t0;
    ASSERT_TRUE(feed_pair(p, now, now));
    int paired = 0;
    for (int i = 1; i <= 10; ++i) {
      now += kPeriod;
      paired += feed_pair(p, now + jump, now) ? 1 : 0;
    }
    // Colour and depth of the first jumped frame are two of the three; the second frame's colour resynchronises.
    EXPECT_EQ(paired, 9) << jump << ": " << p.last_problem();
    EXPECT_EQ(p.resyncs(), 1u);
  }
}

TEST_F(Pairer, ThreeOutOfOrderFramesInARowResynchronise) {
  const int64_t t0 = 1'700'000'000 * kSecond;
  ASSERT_TRUE(feed_pair(pairer, t0, t0));
  // A camera that stamps every frame the same: each later pair is out of order, until the third in a row.
  int paired = 0;
  for (int i = 1; i <= 8; ++i) paired += feed_pair(pairer, t0, t0 + i * kPeriod) ? 1 : 0;
  EXPECT_GE(paired, 3) << pairer.last_problem();
  EXPECT_GE(pairer.resyncs(), 3u);
  EXPECT_GE(pairer.counts().out_of_order, 4u);
}

TEST(PairerCrop, CropFullOnNonSquareImagesIsRejectedWithTheReason) {
  RgbdPairer p(10, CropMode::full, 224);
  Info info;
  p.on_camera_info(info.view());
  EXPECT_FALSE(feed_pair(p, 10 * kSecond, 0));
  EXPECT_NE(p.last_problem().find("--crop full needs square images, these are 320x240"), std::string::npos)
      << p.last_problem();
}

}  // namespace
}  // namespace grconv::camera
