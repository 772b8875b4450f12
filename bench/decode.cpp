// Decode time for one 224×224 frame (blur ×3, peaks, rectangles) on one core; target ≤ 1 ms (docs/contract.md,
// "Programs"). Maps from ../shared golden_0 when present (a realistic Q landscape), else a synthetic blob scene.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/io/npy.hpp"

namespace {

grconv::NetworkOutputs bench_outputs() {
  const std::string golden = GRCONV_SHARED_DIR "/models/grconvnet3_cornell_rgbd_ch16/golden_0.npz";
  grconv::NetworkOutputs o;
  if (std::filesystem::exists(golden)) {
    auto npz = grconv::read_npz(golden);
    o.pos = npz.at("pos").to_float();
    o.cos = npz.at("cos").to_float();
    o.sin = npz.at("sin").to_float();
    o.width = npz.at("width").to_float();
    for (grconv::Tensor* t : {&o.pos, &o.cos, &o.sin, &o.width}) t->shape = {224, 224};
    return o;
  }
  o.pos = o.cos = o.sin = o.width = grconv::Tensor({224, 224});
  for (int y = 0; y < 224; ++y)
    for (int x = 0; x < 224; ++x) {
      const size_t i = size_t(y * 224 + x);
      const float a = 0.6f * std::sin(float(x) * 0.05f) * std::cos(float(y) * 0.07f);
      o.pos.data[i] = std::exp(-float((x - 90) * (x - 90) + (y - 130) * (y - 130)) / 400.0f) + 0.1f * a;
      o.cos.data[i] = std::cos(2 * a);
      o.sin.data[i] = std::sin(2 * a);
      o.width.data[i] = 0.3f + 0.1f * a;
    }
  return o;
}

void decode(benchmark::State& state, grconv::DecodeMode mode, int grasps) {
  const auto outputs = bench_outputs();
  grconv::GraspDecoder decoder({mode, grasps});
  std::vector<grconv::Grasp> out;
  decoder.decode(outputs, out);
  for (auto _ : state) {
    decoder.decode(outputs, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["grasps"] = double(out.size());
}

void BM_DecodeParityTop1(benchmark::State& s) { decode(s, grconv::DecodeMode::parity, 1); }
void BM_DecodeParityTop10(benchmark::State& s) { decode(s, grconv::DecodeMode::parity, 10); }
void BM_DecodeCorrectedTop1(benchmark::State& s) { decode(s, grconv::DecodeMode::corrected, 1); }

void BM_GaussianBlurSigma2(benchmark::State& state) {
  const auto outputs = bench_outputs();
  const auto k = grconv::gaussian_kernel(2.0);
  std::vector<float> out(224 * 224), scratch(224 * 224);
  std::vector<double> line(2 * 224 + 17);
  for (auto _ : state) {
    grconv::gaussian_blur_nearest(outputs.pos.ptr(), out.data(), 224, 224, k, scratch.data(), line.data());
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_FindPeaks(benchmark::State& state) {
  const auto outputs = bench_outputs();
  std::vector<float> q(224 * 224), scratch(grconv::find_peaks_scratch_size(224, 224, 20));
  std::vector<double> line(2 * 224 + 17);
  grconv::gaussian_blur_nearest(outputs.pos.ptr(), q.data(), 224, 224, grconv::gaussian_kernel(2.0), scratch.data(),
                                line.data());
  std::vector<int32_t> cand, peaks;
  cand.reserve(q.size());
  peaks.reserve(10);
  for (auto _ : state) {
    grconv::find_peaks(q.data(), 224, 224, 20, 0.2f, 10, scratch.data(), cand, peaks);
    benchmark::DoNotOptimize(peaks.data());
  }
}

}  // namespace

BENCHMARK(BM_DecodeParityTop1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DecodeParityTop10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DecodeCorrectedTop1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GaussianBlurSigma2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FindPeaks)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
