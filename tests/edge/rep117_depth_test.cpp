// REP 117 depth (32FC1 metres with +Inf too far, -Inf too close, NaN unknown) is missing depth as a 16UC1
// camera's 0 is: the same scene through the camera-topic decoding and the grasp pipeline gives the same grasps
// in both encodings, with a float model and an int8 one (whose input check refuses non-finite values).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "drivers/camera/image_topics.hpp"
#include "edge_test_support.hpp"
#include "grconv-edge/grasp_pipeline.hpp"

namespace grconv::testing {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

// Pairs `rgb` with a depth message of `encoding` bytes through the pairer (what ros1:/ros2: sources do).
camera::Frame through_pairer(const cv::Mat& rgb, const std::string& encoding, const std::vector<uint8_t>& depth,
                             uint32_t step) {
  camera::RgbdPairer pairer(10, camera::CropMode::centre, 224);
  const double k[9] = {300, 0, rgb.cols / 2.0 - 0.5, 0, 300, rgb.rows / 2.0 - 0.5, 0, 0, 1};
  const double d[5] = {};
  camera::CameraInfoView info;
  info.width = uint32_t(rgb.cols);
  info.height = uint32_t(rgb.rows);
  info.distortion_model = "plumb_bob";
  info.k = k;
  info.d = d;
  info.d_count = 5;
  pairer.on_camera_info(info);
  const camera::ImageView colour{10 * kSecond,
                                 "cam",
                                 uint32_t(rgb.cols),
                                 uint32_t(rgb.rows),
                                 uint32_t(rgb.step[0]),
                                 "rgb8",
                                 false,
                                 rgb.data,
                                 rgb.step[0] * size_t(rgb.rows)};
  const camera::ImageView depth_view{10 * kSecond, "cam", uint32_t(rgb.cols), uint32_t(rgb.rows), step,
                                     encoding,     false, depth.data(),       depth.size()};
  pairer.on_colour(colour);
  pairer.on_depth(depth_view);
  camera::Frame frame;
  EXPECT_TRUE(pairer.take_pair(frame)) << pairer.last_problem();
  frame.capture_mono_ns = dds::monotonic_ns();
  return frame;
}

void expect_rep117_same_as_16uc1(const std::string& model) {
  cv::Mat rgb, metres;
  make_scene(5, rgb, metres);
  // The top rows beyond range and a band too close, as a 16UC1 camera sends 0 there and a REP 117 one ±Inf.
  metres(cv::Rect(0, 0, metres.cols, 140)).setTo(0.f);
  metres(cv::Rect(200, 150, 40, 200)).setTo(0.f);
  const size_t n = size_t(metres.total());
  std::vector<uint8_t> mm_bytes(n * 2), m_bytes(n * 4);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  size_t specials = 0;
  for (int r = 0; r < metres.rows; ++r)
    for (int c = 0; c < metres.cols; ++c) {
      const size_t i = size_t(r) * size_t(metres.cols) + size_t(c);
      const float v = metres.at<float>(r, c);
      const uint16_t mm = v > 0 ? uint16_t(std::lround(v * 1000.f)) : 0;
      std::memcpy(&mm_bytes[2 * i], &mm, 2);
      // The same scene in metres: the millimetres (so 1 mm quantisation is the only difference from the truth).
      float f = float(mm) * 0.001f;
      if (mm == 0) f = r < 140 ? kInf : (c >= 200 && c < 240 ? -kInf : std::numeric_limits<float>::quiet_NaN());
      specials += std::isfinite(f) ? 0 : 1;
      std::memcpy(&m_bytes[4 * i], &f, 4);
    }
  ASSERT_GT(specials, size_t(140 * 640)) << "the crop sees infinities";
  std::unique_ptr<Network> network = load_network(model);
  edge::PipelineOptions o;
  o.decode.max_grasps = 5;
  edge::GraspPipeline pipeline(*network, o);
  msg::GraspArray from_mm, from_rep117;
  const camera::Frame a = through_pairer(rgb, "16UC1", mm_bytes, uint32_t(metres.cols * 2));
  const camera::Frame b = through_pairer(rgb, "32FC1", m_bytes, uint32_t(metres.cols * 4));
  ASSERT_NO_THROW(pipeline.run(a, from_mm));
  ASSERT_NO_THROW(pipeline.run(b, from_rep117)) << "±Inf must not reach the network";
  ASSERT_GT(from_mm.grasps.size(), 0u);
  ASSERT_EQ(from_mm.grasps.size(), from_rep117.grasps.size());
  for (size_t i = 0; i < from_mm.grasps.size(); ++i) {
    const msg::Grasp &g = from_mm.grasps[i], &h = from_rep117.grasps[i];
    EXPECT_EQ(g.u, h.u) << i;
    EXPECT_EQ(g.v, h.v) << i;
    EXPECT_NEAR(g.angle, h.angle, 1e-6) << i;
    EXPECT_NEAR(g.quality, h.quality, 1e-6) << i;
    EXPECT_EQ(g.depth_valid, h.depth_valid) << i;
    if (g.depth_valid) {
      EXPECT_NEAR(g.z, h.z, 0.001) << i << ": within the 1 mm of 16UC1";
    }
  }
}

TEST(Rep117Depth, InfinitiesGiveTheSameGraspsAs16UC1FloatModel) {
  TempDir dir;
  expect_rep117_same_as_16uc1(write_random_model(dir / "random_c2.grcv", 2, 11));
}

TEST(Rep117Depth, InfinitiesGiveTheSameGraspsAs16UC1Int8Model) {
  TempDir dir;
  expect_rep117_same_as_16uc1(write_test_model(dir.str(), ModelKind::int8));
}

TEST(Rep117Depth, ThePreprocessorTakesInfinitiesAsMissingAsZeros) {
  // A file source's float depth (a TIFF) is not decoded by the camera topics: the preprocessor's inpainting
  // treats ±Inf as 0 itself.
  cv::Mat rgb, zeros;
  make_scene(6, rgb, zeros);
  cv::Mat infinities = zeros.clone();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int changed = 0;
  for (int r = 0; r < zeros.rows; ++r)
    for (int c = 0; c < zeros.cols; ++c)
      if (zeros.at<float>(r, c) == 0.f) infinities.at<float>(r, c) = (changed++ % 2) ? kInf : -kInf;
  ASSERT_GT(changed, 50);
  Preprocessor pre;
  Tensor a, b;
  const CropWindow crop = centre_crop(480, 640);
  pre.run(RgbdFrame{rgb, zeros}, crop, a);
  ASSERT_NO_THROW(pre.run(RgbdFrame{rgb, infinities}, crop, b));
  ASSERT_EQ(a.numel(), b.numel());
  for (int64_t i = 0; i < a.numel(); ++i) ASSERT_EQ(a.ptr()[i], b.ptr()[i]) << i;
}

}  // namespace
}  // namespace grconv::testing
