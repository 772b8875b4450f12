// Pre-processing against the reference cases (inpainting, normalisation, the camera path) and its contracts.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/photo.hpp>

#include "common/allocation_count.hpp"
#include "kernels/threading/thread_pool.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/preprocess/preprocess.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

using testing::reference_case;
using testing::shared_path;

cv::Mat float_mat(const NpyArray& a) {
  const auto v = testing::to_doubles(a);
  cv::Mat m(int(a.shape[0]), int(a.shape[1]), CV_32FC1);
  for (int i = 0; i < m.rows * m.cols; ++i) m.at<float>(i / m.cols, i % m.cols) = float(v[size_t(i)]);
  return m;
}

cv::Mat rgb_mat(const NpyArray& a) {
  cv::Mat m(int(a.shape[0]), int(a.shape[1]), CV_8UC3);
  std::memcpy(m.data, a.bytes.data(), a.bytes.size());
  return m;
}

TEST(Inpaint, MatchesTheReferenceDepthImageInpaint) {
  GRCONV_REQUIRE_SHARED(reference_case("preproc_case.npz"));
  auto npz = read_npz(shared_path(reference_case("preproc_case.npz")));
  const cv::Mat holes = float_mat(npz.at("depth_with_holes"));
  const Tensor expected = npz.at("depth_inpainted").to_float();
  int missing = 0;
  for (int i = 0; i < holes.rows * holes.cols; ++i) missing += holes.at<float>(i / holes.cols, i % holes.cols) == 0;
  ASSERT_GT(missing, 0);
  cv::Mat out;
  inpaint_depth(holes, out);
  float worst = 0;
  for (int i = 0; i < out.rows * out.cols; ++i)
    worst = std::max(worst, std::abs(out.at<float>(i / out.cols, i % out.cols) - expected.data[size_t(i)]));
  EXPECT_EQ(worst, 0.0f);
  // NaN counts as missing too.
  cv::Mat nan_holes = holes.clone();
  for (int i = 0; i < nan_holes.rows * nan_holes.cols; ++i)
    if (nan_holes.at<float>(i / nan_holes.cols, i % nan_holes.cols) == 0)
      nan_holes.at<float>(i / nan_holes.cols, i % nan_holes.cols) = NAN;
  cv::Mat out2;
  inpaint_depth(nan_holes, out2);
  EXPECT_EQ(cv::norm(out, out2, cv::NORM_INF), 0.0);
  EXPECT_THROW(inpaint_depth(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0)), out), Error);
}

TEST(Normalise, MatchesTheReferenceMeansBitForBit) {
  GRCONV_REQUIRE_SHARED(reference_case("preproc_case.npz"));
  auto npz = read_npz(shared_path(reference_case("preproc_case.npz")));
  // Image.normalise on the RGB: uint8/255 − one scalar mean (float32, numpy pairwise sum).
  const cv::Mat rgb = rgb_mat(npz.at("rgb"));
  cv::Mat f(rgb.rows, rgb.cols, CV_32FC3);
  for (int i = 0; i < rgb.rows * rgb.cols * 3; ++i) f.ptr<float>(0)[i] = float(rgb.data[i]) / 255.0f;
  const float mean = numpy_mean_f32(f, true);
  const Tensor expected = npz.at("rgb_normalised_hwc").to_float();
  for (size_t i = 0; i < expected.data.size(); ++i) ASSERT_EQ(f.ptr<float>(0)[i] - mean, expected.data[i]) << i;
  // DepthImage.normalise: clip(d − mean, −1, 1). The case normalises the float64 image with holes; our float32
  // path agrees to float32 precision.
  const cv::Mat d = float_mat(npz.at("depth_with_holes"));
  const float dmean = numpy_mean_f32(d, true);
  const auto dn = testing::to_doubles(npz.at("depth_normalised"));
  for (int i = 0; i < d.rows * d.cols; ++i)
    ASSERT_NEAR(std::clamp(d.at<float>(i / d.cols, i % d.cols) - dmean, -1.0f, 1.0f), dn[size_t(i)], 1e-6) << i;
}

TEST(Preprocessor, ReproducesTheGoldenNetworkInput) {
  GRCONV_REQUIRE_SHARED(testing::golden_dir_rel() + "/golden_0.npz");
  auto npz = read_npz(shared_path(testing::golden_dir_rel() + "/golden_0.npz"));
  RgbdFrame frame{rgb_mat(npz.at("raw_rgb")), float_mat(npz.at("raw_depth"))};
  Preprocessor pre;
  Tensor x;
  pre.run(frame, {0, 0, 224}, x);
  const Tensor expected = npz.at("x").to_float();
  ASSERT_EQ(x.numel(), expected.numel());
  for (size_t i = 0; i < x.data.size(); ++i) ASSERT_EQ(x.data[i], expected.data[i]) << "element " << i;
}

TEST(Preprocessor, CameraQuirkModeReproducesTheReferenceCameraPath) {
  GRCONV_REQUIRE_SHARED(reference_case("camera_pipeline_case.npz"));
  auto npz = read_npz(shared_path(reference_case("camera_pipeline_case.npz")));
  NpyArray depth = npz.at("depth");
  depth.shape = {480, 640};
  RgbdFrame frame{rgb_mat(npz.at("rgb")), float_mat(depth)};
  PreprocessOptions opt;
  opt.depth_normalisation = DepthNormalisation::camera_quirk;
  opt.inpaint = false;  // CameraData does not inpaint
  Preprocessor pre(opt);
  const CropWindow crop = centre_crop(480, 640);
  EXPECT_EQ(crop.top, 128);
  EXPECT_EQ(crop.left, 208);
  Tensor x;
  pre.run(frame, crop, x);
  const Tensor expected = npz.at("x").to_float();
  for (size_t i = 0; i < x.data.size(); ++i) ASSERT_EQ(x.data[i], expected.data[i]) << "element " << i;
  // And the reference's decoded grasp for the case's network outputs.
  const auto ref = testing::read_json(shared_path(reference_case("camera_pipeline_case.json")));
  NetworkOutputs o{npz.at("pos").to_float(), npz.at("cos").to_float(), npz.at("sin").to_float(),
                   npz.at("width").to_float()};
  for (Tensor* t : {&o.pos, &o.cos, &o.sin, &o.width}) t->shape = {224, 224};
  std::vector<Grasp> g;
  GraspDecoder().decode(o, g);
  ASSERT_EQ(g.size(), 1u);
  const auto& e = ref.at("detected_grasp_in_crop");
  EXPECT_EQ(g[0].row, e.at("center_row_col")[0].get<int>());
  EXPECT_EQ(g[0].col, e.at("center_row_col")[1].get<int>());
  EXPECT_NEAR(g[0].angle, e.at("angle_rad").get<double>(), 1e-6);
  EXPECT_NEAR(g[0].length, e.at("length_px").get<double>(), 1e-4);
  EXPECT_NEAR(g[0].quality, e.at("quality").get<double>(), 1e-6);
  EXPECT_EQ(g[0].col + crop.left, ref.at("full_frame_pixel_u_v")[0].get<int>());
  EXPECT_EQ(g[0].row + crop.top, ref.at("full_frame_pixel_u_v")[1].get<int>());
}

TEST(Preprocessor, ChannelOrderAndModes) {
  cv::Mat rgb(240, 320, CV_8UC3, cv::Scalar(255, 0, 0));  // pure red (R first)
  cv::Mat depth(240, 320, CV_32FC1, cv::Scalar(0.5));
  depth.at<float>(100, 100) = 0.9f;
  RgbdFrame frame{rgb, depth};
  const CropWindow crop = centre_crop(240, 320, 224);
  Tensor x;
  Preprocessor({InputMode::rgbd}).run(frame, crop, x);
  ASSERT_EQ(x.shape, (Shape{4, 224, 224}));
  const size_t plane = 224 * 224;
  // R = 1 − mean(1, 0, 0) = 2/3; G = B = −1/3; depth mean-subtracted.
  EXPECT_NEAR(x.data[plane + 5], 2.0f / 3.0f, 1e-6f);
  EXPECT_NEAR(x.data[2 * plane + 5], -1.0f / 3.0f, 1e-6f);
  EXPECT_NEAR(x.data[3 * plane + 5], -1.0f / 3.0f, 1e-6f);
  EXPECT_LT(x.data[5], 0.0f);
  Preprocessor({InputMode::depth}).run(frame, crop, x);
  EXPECT_EQ(x.shape, (Shape{1, 224, 224}));
  Preprocessor({InputMode::rgb}).run(frame, crop, x);
  EXPECT_EQ(x.shape, (Shape{3, 224, 224}));
  EXPECT_NEAR(x.data[0], 2.0f / 3.0f, 1e-6f);
}

TEST(Preprocessor, InpaintsHolesInTheCrop) {
  cv::Mat rgb(224, 224, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat depth(224, 224, CV_32FC1, cv::Scalar(0.8));
  for (int y = 100; y < 104; ++y)
    for (int x = 100; x < 104; ++x) depth.at<float>(y, x) = (x % 2) ? 0.0f : NAN;
  Tensor with, without;
  Preprocessor().run({rgb, depth}, {0, 0, 224}, with);
  PreprocessOptions off;
  off.inpaint = false;
  Preprocessor(off).run({rgb, depth}, {0, 0, 224}, without);
  EXPECT_NEAR(with.data[102 * 224 + 102], 0.0f, 1e-5f);  // filled with 0.8 ≈ the mean
  for (float v : with.data) ASSERT_TRUE(std::isfinite(v));
}

TEST(Preprocessor, RejectsBadFramesAndWindows) {
  cv::Mat rgb(100, 100, CV_8UC3), depth(100, 100, CV_32FC1, cv::Scalar(1));
  Tensor x;
  Preprocessor pre;
  EXPECT_THROW(pre.run({rgb, depth}, {0, 0, 224}, x), Error);                        // window larger than the frame
  EXPECT_THROW(pre.run({rgb, depth}, {-1, 0, 50}, x), Error);                        // negative offset
  EXPECT_THROW(pre.run({cv::Mat(), depth}, {0, 0, 100}, x), Error);                  // no RGB for rgbd
  EXPECT_THROW(pre.run({rgb, cv::Mat(100, 100, CV_16UC1)}, {0, 0, 100}, x), Error);  // depth not float
  EXPECT_THROW(centre_crop(100, 100, 224), Error);
  EXPECT_THROW(full_frame(480, 640), Error);
  EXPECT_THROW(input_mode_for_channels(2), Error);
  const CropWindow c = crop_around(470, 5, 480, 640, 224);  // clamped into the frame
  EXPECT_EQ(c.top, 256);
  EXPECT_EQ(c.left, 0);
}

TEST(Preprocessor, ResizesALargeWindowToTheOutputSize) {
  cv::Mat rgb(448, 448, CV_8UC3, cv::Scalar(100, 150, 200));
  cv::Mat depth(448, 448, CV_32FC1, cv::Scalar(1.0));
  for (int y = 0; y < 448; ++y)
    for (int x = 224; x < 448; ++x) depth.at<float>(y, x) = 2.0f;
  Tensor x;
  Preprocessor().run({rgb, depth}, full_frame(448, 448), x);
  ASSERT_EQ(x.shape, (Shape{4, 224, 224}));
  EXPECT_NEAR(x.data[10 * 224 + 10], -0.5f, 1e-6f);  // left half 1 m, mean 1.5
  EXPECT_NEAR(x.data[10 * 224 + 200], 0.5f, 1e-6f);
  EXPECT_GT(x.data[10 * 224 + 112], -0.5f);  // anti-aliased edge
  EXPECT_LT(x.data[10 * 224 + 112], 0.5f);
  cv::Mat small;
  reference_resize(rgb, 224, 224, small);
  EXPECT_EQ(small.at<cv::Vec3b>(50, 50), cv::Vec3b(100, 150, 200));
}

TEST(Preprocessor, SharingAThreadPoolGivesTheSameBitsAndTheSameErrors) {
  // A 640×480 frame with scattered holes (inpainting runs), a centre crop and a resized full-frame window.
  cv::Mat rgb(480, 640, CV_8UC3), depth(480, 640, CV_32FC1);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(x % 251), uint8_t(y % 241), uint8_t((x + y) % 239));
      depth.at<float>(y, x) = (x * 31 + y * 17) % 199 == 0 ? 0.0f : 0.6f + 0.0003f * float(x) + 0.0002f * float(y);
    }
  const RgbdFrame frame{rgb, depth};
  const RgbdFrame square{rgb(cv::Rect(0, 0, 448, 448)), depth(cv::Rect(0, 0, 448, 448))};
  kernels::ThreadPool pool(2);
  for (InputMode mode : {InputMode::rgbd, InputMode::depth, InputMode::rgb}) {
    SCOPED_TRACE(to_string(mode));
    PreprocessOptions options;
    options.mode = mode;
    Preprocessor serial(options), pooled(options);
    for (const auto& [f, crop] : {std::pair{frame, centre_crop(480, 640)}, {square, full_frame(448, 448)}}) {
      Tensor expect, got;
      serial.run(f, crop, expect);
      pooled.run(f, crop, got, &pool);
      EXPECT_EQ(got.shape, expect.shape);
      EXPECT_EQ(got.data, expect.data);
    }
  }
  // An error inside a pool task (no valid depth to inpaint from) comes out as the same grconv::Error.
  const RgbdFrame no_depth{rgb, cv::Mat(480, 640, CV_32FC1, cv::Scalar(0))};
  Preprocessor pre;
  Tensor x;
  EXPECT_THROW(pre.run(no_depth, centre_crop(480, 640), x, &pool), Error);
  EXPECT_THROW(pre.run({cv::Mat(), depth}, centre_crop(480, 640), x, &pool), Error);
  pre.run(frame, centre_crop(480, 640), x, &pool);  // and the next good frame goes through
  EXPECT_EQ(x.shape, (Shape{4, 224, 224}));
}

TEST(HotPath, PreprocessAndDecodeAllocateNothingPerFrame) {
  cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(30, 60, 90));
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.7));
  for (int y = 0; y < 480; ++y) depth.at<float>(y, y % 640) = 0.75f;
  // Holes inside the crop (0 and NaN, as a depth sensor marks them): inpainting runs on every frame.
  for (int y = 150; y < 340; y += 7) depth.at<float>(y, 230 + (y * 13) % 180) = (y % 2) ? 0.0f : std::nanf("");
  depth(cv::Rect(300, 200, 12, 9)).setTo(0.0f);
  const RgbdFrame frame{rgb, depth};
  Preprocessor pre;
  Tensor x;
  const CropWindow crop = centre_crop(480, 640);
  pre.run(frame, crop, x);  // warm-up sizes the buffers
  NetworkOutputs o{Tensor({224, 224}, 0.1f), Tensor({224, 224}, 1.0f), Tensor({224, 224}, 0.0f),
                   Tensor({224, 224}, 0.3f)};
  for (int r = 95; r < 105; ++r)
    for (int c = 95; c < 105; ++c) o.pos.data[size_t(r * 224 + c)] = 0.9f;
  GraspDecoder decoder({DecodeMode::parity, 5});
  std::vector<Grasp> grasps;
  decoder.decode(o, grasps);
  // Sharing a pool (the network's): no allocation either once the first frame has sized the per-thread lines.
  kernels::ThreadPool pool(2);
  pre.run(frame, crop, x, &pool);
  decoder.decode(o, grasps, &pool);
  const long before = testing::allocation_count(), opencv_before = testing::opencv_allocation_count();
  for (int i = 0; i < 3; ++i) {
    pre.run(frame, crop, x);
    decoder.decode(o, grasps);
    pre.run(frame, crop, x, &pool);
    decoder.decode(o, grasps, &pool);
  }
  EXPECT_EQ(testing::allocation_count() - before, 0);
  EXPECT_EQ(testing::opencv_allocation_count() - opencv_before, 0);
  EXPECT_EQ(grasps.size(), 1u);
}

}  // namespace
}  // namespace grconv
