// Grasp decoding against the reference post-processing (golden_0) and hand-made peak cases.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kernels/threading/thread_pool.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/decode/grasp_rectangle.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

using testing::golden_dir_rel;
using testing::read_json;
using testing::shared_path;
using testing::ulp_distance;

NetworkOutputs golden_outputs(std::map<std::string, NpyArray>& npz) {
  NetworkOutputs o;
  o.pos = npz.at("pos").to_float();
  o.cos = npz.at("cos").to_float();
  o.sin = npz.at("sin").to_float();
  o.width = npz.at("width").to_float();
  for (Tensor* t : {&o.pos, &o.cos, &o.sin, &o.width}) t->shape = {224, 224};
  return o;
}

TEST(GaussianKernel, MatchesScipyRadiusAndNormalisation) {
  const auto k2 = gaussian_kernel(2.0);
  const auto k1 = gaussian_kernel(1.0);
  EXPECT_EQ(k2.size(), 17u);  // radius int(4σ + 0.5) = 8
  EXPECT_EQ(k1.size(), 9u);   // radius 4
  double sum = 0;
  for (double v : k2) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-15);
  for (size_t i = 0; i < k2.size(); ++i) EXPECT_EQ(k2[i], k2[k2.size() - 1 - i]);
  EXPECT_NEAR(k2[8] / k2[9], std::exp(0.125), 1e-12);
}

TEST(GaussianBlur, ReplicatesTheBorderAndPreservesConstants) {
  const int h = 9, w = 13;
  std::vector<float> in(size_t(h * w), 0.75f), out(in.size()), scratch(in.size());
  std::vector<double> line(size_t(2 * w + 17));
  gaussian_blur_nearest(in.data(), out.data(), h, w, gaussian_kernel(2.0), scratch.data(), line.data());
  for (float v : out) EXPECT_NEAR(v, 0.75f, 1e-6f);
  // A step at the left edge: with a replicated border the first column stays at the edge value side.
  for (int y = 0; y < h; ++y) in[size_t(y * w)] = 10.0f;
  gaussian_blur_nearest(in.data(), out.data(), h, w, gaussian_kernel(1.0), scratch.data(), line.data());
  EXPECT_GT(out[0], out[1]);
  EXPECT_GT(out[1], out[2]);
  EXPECT_NEAR(out[size_t(w - 1)], 0.75f, 1e-6f);
}

TEST(GraspDecoder, ReproducesTheReferencePostProcessedMaps) {
  GRCONV_REQUIRE_SHARED(golden_dir_rel() + "/golden_0.npz");
  auto npz = read_npz(shared_path(golden_dir_rel() + "/golden_0.npz"));
  const NetworkOutputs outputs = golden_outputs(npz);
  GraspDecoder decoder;
  std::vector<Grasp> grasps;
  decoder.decode(outputs, grasps);
  const Tensor q = npz.at("q_img").to_float(), ang = npz.at("ang_img").to_float(), wid = npz.at("width_img").to_float();
  int64_t worst_q = 0, worst_w = 0;
  float worst_ang = 0;
  for (size_t i = 0; i < q.data.size(); ++i) {
    worst_q = std::max(worst_q, ulp_distance(decoder.quality_map().data[i], q.data[i]));
    worst_w = std::max(worst_w, ulp_distance(decoder.width_map().data[i], wid.data[i]));
    worst_ang = std::max(worst_ang, std::abs(decoder.angle_map().data[i] - ang.data[i]));
  }
  EXPECT_EQ(worst_q, 0) << "Q map should be bit-identical to scipy's gaussian_filter";
  EXPECT_EQ(worst_w, 0) << "width map should be bit-identical";
  EXPECT_LE(worst_ang, 2.5e-7f) << "angle map (float32 atan2 may differ by an ulp)";
}

TEST(GraspDecoder, DetectsTheReferenceGraspsOnGolden0) {
  GRCONV_REQUIRE_SHARED(golden_dir_rel() + "/golden_0_grasps.json");
  auto npz = read_npz(shared_path(golden_dir_rel() + "/golden_0.npz"));
  const auto ref = read_json(shared_path(golden_dir_rel() + "/golden_0_grasps.json")).at("results").at(0);
  const NetworkOutputs outputs = golden_outputs(npz);
  for (const char* key : {"grasps_no_grasps_1", "grasps_no_grasps_10"}) {
    const auto& expected = ref.at(key);
    GraspDecoder decoder({DecodeMode::parity, int(std::string(key).ends_with("_10") ? 10 : 1)});
    std::vector<Grasp> grasps;
    decoder.decode(outputs, grasps);
    ASSERT_EQ(grasps.size(), expected.size()) << key;
    for (size_t i = 0; i < grasps.size(); ++i) {
      const auto& e = expected[i];
      EXPECT_NEAR(grasps[i].row, e.at("center_row_col")[0].get<int>(), 1) << key << " #" << i;
      EXPECT_NEAR(grasps[i].col, e.at("center_row_col")[1].get<int>(), 1);
      EXPECT_NEAR(grasps[i].angle, e.at("angle_rad").get<double>(), std::numbers::pi / 180);
      EXPECT_NEAR(grasps[i].length, e.at("length_px").get<double>(), 1.0);
      EXPECT_NEAR(grasps[i].width, e.at("width_px").get<double>(), 1.0);
      EXPECT_NEAR(grasps[i].quality, e.at("quality").get<double>(), 1e-6);
      // Exactly, in fact: same centre, float32 values within an ulp.
      EXPECT_EQ(grasps[i].row, e.at("center_row_col")[0].get<int>());
      EXPECT_EQ(grasps[i].col, e.at("center_row_col")[1].get<int>());
      // The value at the peak equals the full smoothed maps' (computed the other way).
      const size_t at = size_t(grasps[i].row * 224 + grasps[i].col);
      EXPECT_EQ(grasps[i].angle, decoder.angle_map().data[at]);
      EXPECT_EQ(grasps[i].length, decoder.width_map().data[at]);
      const GraspRectangle rect = rectangle_from_detection(grasps[i]);
      for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(rect.points[size_t(k)].row, e.at("rect_points_row_col")[k][0].get<double>(), 1e-4);
        EXPECT_NEAR(rect.points[size_t(k)].col, e.at("rect_points_row_col")[k][1].get<double>(), 1e-4);
      }
    }
  }
}

// Peak finding on hand-made maps.
struct PeakCase {
  int h = 64, w = 64;
  std::vector<float> q = std::vector<float>(size_t(64 * 64), 0.0f);
  float& at(int r, int c) { return q[size_t(r * w + c)]; }
  std::vector<int32_t> peaks(int n, int min_distance = 20, float thr = 0.2f) {
    std::vector<float> scratch(find_peaks_scratch_size(h, w, min_distance));
    std::vector<int32_t> cand, out;
    find_peaks(q.data(), h, w, min_distance, thr, n, scratch.data(), cand, out);
    return out;
  }
};

TEST(FindPeaks, ExcludesTheBorderAndKeepsTheBestInterior) {
  PeakCase c;
  c.at(5, 30) = 0.9f;  // in the 20-px border: excluded (as golden input 2's global max)
  c.at(30, 30) = 0.5f;
  c.at(30, 43) = 0.4f;  // within 20 px of a higher pixel: not a 41×41 local max
  auto p = c.peaks(5);
  // (5,30) is 25 rows from (30,30), outside its 41×41 window, so (30,30) is a local maximum.
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], 30 * 64 + 30);
}

TEST(FindPeaks, ThresholdIsStrict) {
  PeakCase c;
  c.at(30, 30) = 0.2f;
  EXPECT_TRUE(c.peaks(1).empty());
  c.at(30, 30) = std::nextafter(0.2f, 1.0f);
  EXPECT_EQ(c.peaks(1).size(), 1u);
}

TEST(FindPeaks, PlateauIsThinnedByChebyshevSpacing) {
  PeakCase c;
  c.h = c.w = 100;
  c.q.assign(100 * 100, 0.0f);
  for (int col = 30; col <= 70; ++col) c.at(50, col) = 0.8f;  // a flat ridge: every pixel is a window max
  auto p = c.peaks(10);
  // Raster order among equals, then spacing ≥ 20 (exactly 20 is kept): cols 30, 50, 70.
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], 50 * 100 + 30);
  EXPECT_EQ(p[1], 50 * 100 + 50);
  EXPECT_EQ(p[2], 50 * 100 + 70);
  EXPECT_EQ(c.peaks(2).size(), 2u);
}

TEST(FindPeaks, ConstantImageHasNoPeaks) {
  PeakCase c;
  c.q.assign(c.q.size(), 0.7f);
  EXPECT_TRUE(c.peaks(3).empty());
}

TEST(GraspDecoder, CorrectedModeFixesWidthScaleAndAngleWrap) {
  const int s = 64;
  NetworkOutputs o;
  o.pos = Tensor({s, s}, 0.0f);
  o.cos = Tensor({s, s}, -1.0f);  // 2θ = ±π: θ = ±90°
  o.sin = Tensor({s, s}, 0.0f);
  o.width = Tensor({s, s}, 0.5f);
  for (int y = 28; y <= 36; ++y)
    for (int x = 28; x <= 36; ++x) o.pos.data[size_t(y * s + x)] = 1.0f;
  // Alternate the sign of sin: the raw angle flips between +90° and −90° pixel to pixel.
  for (int i = 0; i < s * s; ++i) o.sin.data[size_t(i)] = (i % 2) ? 1e-3f : -1e-3f;
  std::vector<Grasp> parity, corrected;
  GraspDecoder({DecodeMode::parity}, s, s).decode(o, parity);
  GraspDecoder({DecodeMode::corrected}, s, s).decode(o, corrected);
  ASSERT_EQ(parity.size(), 1u);
  ASSERT_EQ(corrected.size(), 1u);
  EXPECT_NEAR(parity[0].length, 75.0f, 1e-3f);            // 0.5 × 150
  EXPECT_NEAR(corrected[0].length, 0.5f * 32.0f, 1e-3f);  // 0.5 × S/2
  EXPECT_LT(std::abs(parity[0].angle), 0.2f);             // averaged across the wrap: near 0, wrong
  EXPECT_GT(std::abs(corrected[0].angle), 1.5f);          // stays near ±π/2
}

TEST(GraspDecoder, SharingAThreadPoolGivesTheSameMapAndGrasps) {
  // Odd size (rows do not split evenly into bands), several peaks, a noisy Q so every bit of the blur counts.
  const int h = 113, w = 97;
  NetworkOutputs o;
  o.pos = Tensor({h, w}), o.cos = Tensor({h, w}), o.sin = Tensor({h, w}), o.width = Tensor({h, w});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      o.pos.data[i] = 0.8f * std::exp(-float((x - 30) * (x - 30) + (y - 40) * (y - 40)) / 60.0f) +
                      0.6f * std::exp(-float((x - 70) * (x - 70) + (y - 80) * (y - 80)) / 90.0f) +
                      0.01f * float((x * 7 + y * 13) % 11);
      o.cos.data[i] = std::cos(0.05f * float(x)), o.sin.data[i] = std::sin(0.03f * float(y));
      o.width.data[i] = 0.1f + 0.001f * float(x + y);
    }
  GraspDecoder serial({DecodeMode::parity, 4, 10}, h, w);
  std::vector<Grasp> expect;
  serial.decode(o, expect);
  ASSERT_EQ(expect.size(), 2u);
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    kernels::ThreadPool pool(threads);
    GraspDecoder pooled({DecodeMode::parity, 4, 10}, h, w);
    std::vector<Grasp> got;
    for (int frame = 0; frame < 2; ++frame) pooled.decode(o, got, &pool);
    EXPECT_EQ(pooled.quality_map().data, serial.quality_map().data);
    ASSERT_EQ(got.size(), expect.size());
    for (size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].row, expect[k].row);
      EXPECT_EQ(got[k].col, expect[k].col);
      EXPECT_EQ(got[k].angle, expect[k].angle);
      EXPECT_EQ(got[k].length, expect[k].length);
      EXPECT_EQ(got[k].quality, expect[k].quality);
    }
  }
}

TEST(GraspDecoder, RejectsMapsOfTheWrongSize) {
  GraspDecoder decoder;
  NetworkOutputs o;
  o.pos = o.cos = o.sin = o.width = Tensor({100, 100});
  std::vector<Grasp> g;
  EXPECT_THROW(decoder.decode(o, g), Error);
  EXPECT_THROW(parse_decode_mode("fast"), Error);
  EXPECT_THROW(GraspDecoder({DecodeMode::parity, 0}), Error);
}

}  // namespace
}  // namespace grconv
