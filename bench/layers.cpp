// bench_layers: the int8 GR-ConvNet3 per layer and per stage, for every available ISA on 1 and 2 threads.
//   network/C<c>/<isa>/threads:N   the whole network through the real executor (quant::Int8Executor)
//   layers/C<c>/<isa>/threads:N    the same layers chained in order (each layer reads the previous output, so
//                                  caches are as in a real frame), each layer timed; a per-layer table
//                                  (median ms, GMAC/s, % of peak) is printed after the run
//   stage/preprocess, stage/decode  the CPU stages around the network (640×480 RGB-D frame → 224 input; maps →
//                                  grasps), on 1 and 2 threads
// Weights are random but consistent (bench/random_int8_model.hpp): timing does not depend on their values.
//
//   bench_layers [--channels=16|32] [--no_scalar] [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_common.hpp"
#include "bench/layer_shapes.hpp"
#include "bench/random_int8_model.hpp"
#include "kernels/cpu/cpu_features.hpp"
#include "kernels/int8/dispatch.hpp"
#include "kernels/threading/thread_pool.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/preprocess/preprocess.hpp"
#include "model/runtime/quant/int8_executor.hpp"

namespace {

using namespace grconv;
namespace k8 = kernels::int8;

constexpr int kSize = 224;

struct AlignedBuffer {
  struct Free {
    void operator()(uint8_t* p) const { ::operator delete(p, std::align_val_t(64)); }
  };
  std::unique_ptr<uint8_t, Free> ptr;
  explicit AlignedBuffer(size_t n) : ptr(static_cast<uint8_t*>(::operator new(n < 64 ? 64 : n, std::align_val_t(64)))) {
    std::memset(ptr.get(), 0, n < 64 ? 64 : n);
  }
  uint8_t* get() const { return ptr.get(); }
};

Tensor random_input(int n, uint32_t seed) {
  Tensor t({n, kSize, kSize});
  std::mt19937 rng(seed);
  std::normal_distribution<float> d(0.0f, 0.3f);
  for (float& v : t.data) v = d(rng);
  return t;
}

// The int8 layers in order, each with its own input/output buffers (no arena reuse: simpler, same work).
class LayerChain {
 public:
  struct Layer {
    std::string name;
    quant::QLayerKind kind;
    k8::ConvGeometry g;
    std::unique_ptr<AlignedBuffer> packed;
    int in = 0, out = -1, residual = -1;
    k8::OutputStage stage;
    int64_t macs = 0;
  };

  LayerChain(const quant::QuantizedModel& m, const k8::Int8Kernels& k, int threads) : kernels_(k) {
    const auto names = quant::int8_tensor_names(m.arch);
    auto index_of = [&](const std::string& n) {
      return n.empty() ? -1 : int(std::find(names.begin(), names.end(), n) - names.begin());
    };
    const size_t nt = names.size();
    std::vector<int> h(nt), w(nt), c(nt), halo(nt, 0);
    h[0] = w[0] = kSize, c[0] = m.arch.input_channels;
    const auto shapes = bench::int8_layers(m.arch.channels, m.arch.input_channels, kSize);
    for (const auto& l : m.layers) {
      Layer s;
      s.name = l.name, s.kind = l.kind;
      s.in = index_of(l.input), s.out = index_of(l.output), s.residual = index_of(l.residual);
      auto& g = s.g;
      g.in_h = h[size_t(s.in)], g.in_w = w[size_t(s.in)], g.in_c = l.in_channels, g.out_c = l.out_channels;
      g.kernel = l.kernel, g.stride = l.stride, g.pad_top = g.pad_left = l.padding;
      const bool transposed = l.kind == quant::QLayerKind::conv_transpose;
      g.out_h = transposed ? (g.in_h - 1) * l.stride - 2 * l.padding + l.kernel + l.output_padding
                           : (g.in_h + 2 * l.padding - l.kernel) / l.stride + 1;
      g.out_w = transposed ? (g.in_w - 1) * l.stride - 2 * l.padding + l.kernel + l.output_padding
                           : (g.in_w + 2 * l.padding - l.kernel) / l.stride + 1;
      halo[size_t(s.in)] = std::max(halo[size_t(s.in)], k8::input_halo(g, transposed));
      if (s.out >= 0) h[size_t(s.out)] = g.out_h, w[size_t(s.out)] = g.out_w, c[size_t(s.out)] = g.out_c;
      for (const auto& shape : shapes)  // what actually runs: the executor's "heads" is conv6 ∘ heads
        if (shape.name == l.name) s.macs = shape.macs;
      if (s.kind == quant::QLayerKind::heads && g.kernel > 2) s.name = "conv6+heads";
      layers_.push_back(std::move(s));
    }
    for (size_t t = 0; t < nt; ++t) {
      k8::ActivationView v;
      v.h = h[t], v.w = w[t], v.c = c[t], v.halo = halo[t];
      v.zero_point = m.tensors.at(names[t]).zero_point;
      v.pixel_stride = k8::channel_stride(v.c);
      v.row_stride = int64_t(v.w + 2 * v.halo) * v.pixel_stride;
      const size_t body = size_t(v.row_stride) * size_t(v.h + 2 * v.halo);
      buffers_.push_back(std::make_unique<AlignedBuffer>(body + 2 * k8::kActivationGuardBytes));
      std::memset(buffers_.back()->get() + k8::kActivationGuardBytes, v.zero_point, body);
      v.data = buffers_.back()->get() + k8::kActivationGuardBytes + int64_t(v.halo) * v.row_stride +
               int64_t(v.halo) * v.pixel_stride;
      views_.push_back(v);
    }
    size_t scratch = 0;
    for (size_t i = 0; i < layers_.size(); ++i) {
      Layer& s = layers_[i];
      const auto& l = m.layers[i];
      k8::ConvParams p;
      p.weights = l.weights.data(), p.bias = l.bias.data();
      p.multiplier = l.multiplier.empty() ? nullptr : l.multiplier.data();
      p.shift = l.shift.empty() ? nullptr : l.shift.data();
      p.output_scale = l.output_scale.empty() ? nullptr : l.output_scale.data();
      p.input_zero_point = views_[size_t(s.in)].zero_point;
      if (s.kind == quant::QLayerKind::heads) {
        s.packed = std::make_unique<AlignedBuffer>(k.heads.packed_size(s.g));
        k.heads.pack(s.g, p, s.packed->get());
        scratch = std::max(scratch, k.heads.scratch_size(s.g));
      } else {
        const k8::ConvOp& op = s.kind == quant::QLayerKind::conv ? k.conv : k.conv_transpose;
        s.packed = std::make_unique<AlignedBuffer>(op.packed_size(s.g));
        op.pack(s.g, p, s.packed->get());
        scratch = std::max(scratch, op.scratch_size(s.g));
        const int32_t zp = views_[size_t(s.out)].zero_point;
        s.stage.zero_point = zp, s.stage.clamp_min = l.relu ? zp : 0, s.stage.clamp_max = 255;
        if (s.residual >= 0) {
          s.stage.residual = &views_[size_t(s.residual)];
          s.stage.residual_multiplier = l.residual_multiplier, s.stage.residual_shift = l.residual_shift;
        }
      }
    }
    scratch_per_thread_ = (scratch + 127) / 64 * 64;
    scratch_ = std::make_unique<AlignedBuffer>(scratch_per_thread_ * size_t(threads));
    for (int o = 0; o < 4; ++o) maps_.emplace_back(size_t(kSize) * kSize);
    planes_.row_stride = kSize;
    for (int o = 0; o < 4; ++o) planes_.planes[o] = maps_[size_t(o)].data();
    // Real data through the chain: quantize a random input once.
    const Tensor input = random_input(m.arch.input_channels, 5);
    const auto& input_scale = m.tensors.at("input").scale;
    std::vector<float> inv(input_scale.size());
    for (size_t i = 0; i < inv.size(); ++i) inv[i] = float(1.0 / input_scale[i]);
    k.quantize_input(input.ptr(), inv.data(), views_[0], 0, kSize);
  }

  const std::vector<Layer>& layers() const { return layers_; }

  void run_layer(size_t i, kernels::ThreadPool& pool) {
    const Layer& s = layers_[i];
    const int rows = s.g.out_h;
    const int tasks = pool.threads() == 1 ? 1 : std::min(rows, pool.threads() * 4);
    const k8::ActivationView& in = views_[size_t(s.in)];
    pool.parallel_for(tasks, [&](int task, int worker) {
      const int r0 = int(int64_t(rows) * task / tasks), r1 = int(int64_t(rows) * (task + 1) / tasks);
      void* scratch = scratch_->get() + scratch_per_thread_ * size_t(worker);
      if (s.kind == quant::QLayerKind::heads) kernels_.heads.run(s.g, s.packed->get(), in, planes_, r0, r1, scratch);
      else if (s.kind == quant::QLayerKind::conv)
        kernels_.conv.run(s.g, s.packed->get(), in, s.stage, views_[size_t(s.out)], r0, r1, scratch);
      else kernels_.conv_transpose.run(s.g, s.packed->get(), in, s.stage, views_[size_t(s.out)], r0, r1, scratch);
    });
  }

 private:
  const k8::Int8Kernels& kernels_;
  std::vector<Layer> layers_;
  std::vector<std::unique_ptr<AlignedBuffer>> buffers_;
  std::vector<k8::ActivationView> views_;
  std::vector<std::vector<float>> maps_;
  k8::FloatPlanes planes_;
  std::unique_ptr<AlignedBuffer> scratch_;
  size_t scratch_per_thread_ = 0;
};

// Per-layer times of every layers/ benchmark (all iterations of all repetitions), for the summary table.
struct LayerTimes {
  std::vector<std::string> names;
  std::vector<int64_t> macs;
  std::vector<std::vector<double>> seconds;  // [layer][sample]
};
std::map<std::string, LayerTimes>& layer_times() {
  static std::map<std::string, LayerTimes> m;
  return m;
}

// Seconds per frame of every network/ repetition, by "C<c>/<isa>/<threads>".
std::map<std::string, std::vector<double>>& network_seconds() {
  static std::map<std::string, std::vector<double>> m;
  return m;
}

const k8::Int8Kernels* table_or_skip(benchmark::State& state, kernels::Isa isa) {
  try {
    return &k8::int8_kernels(isa);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

void bm_layers(benchmark::State& state, int channels, kernels::Isa isa, int threads) {
  const k8::Int8Kernels* table = table_or_skip(state, isa);
  if (!table) return;
  kernels::ThreadPool pool(threads);
  LayerChain chain(bench::random_int8_model(channels), *table, threads);
  const size_t n = chain.layers().size();
  for (size_t i = 0; i < n; ++i) chain.run_layer(i, pool);  // warm-up
  const std::string key = "C" + std::to_string(channels) + "/" + kernels::isa_name(isa) +
                          "/threads:" + std::to_string(threads);
  LayerTimes& times = layer_times()[key];
  if (times.names.empty()) {
    for (const auto& l : chain.layers()) times.names.push_back(l.name), times.macs.push_back(l.macs);
    times.seconds.resize(n);
  }
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    for (size_t i = 0; i < n; ++i) {
      const auto t0 = clock::now();
      chain.run_layer(i, pool);
      times.seconds[i].push_back(std::chrono::duration<double>(clock::now() - t0).count());
    }
  }
  const double macs = double(bench::int8_executed_macs(channels));
  state.counters["GMAC/s"] = benchmark::Counter(macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  const double peak = bench::machine_int8_peak(threads).gmac_per_s;
  state.counters["peak_GMAC/s"] = peak;
}

void bm_network(benchmark::State& state, int channels, kernels::Isa isa, int threads) {
  const k8::Int8Kernels* table = table_or_skip(state, isa);
  if (!table) return;
  quant::ExecutorOptions options;
  options.threads = threads;
  quant::Int8Executor executor(bench::random_int8_model(channels), *table, options);
  const Tensor input = random_input(4, 9);
  NetworkOutputs out;
  executor.run(input, out);  // warm-up (plans, sizes the outputs)
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) executor.run(input, out);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                         double(state.iterations());
  // GMAC/s and % of peak on the MACs that run (conv6 ∘ heads composed); model_GMAC/s as the peers count.
  const double macs = double(bench::int8_executed_macs(channels));
  const double model_macs = double(bench::network_macs(channels));
  state.counters["GMAC/s"] = benchmark::Counter(macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["model_GMAC/s"] = benchmark::Counter(model_macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  const double peak = bench::machine_int8_peak(threads).gmac_per_s;  // right now, on the same threads
  state.counters["peak_GMAC/s"] = peak;
  if (peak > 0) state.counters["pct_peak"] = 100.0 * macs * 1e-9 / seconds / peak;
  network_seconds()["C" + std::to_string(channels) + "/" + kernels::isa_name(isa) + "/" + std::to_string(threads)]
      .push_back(seconds);
  state.SetLabel(executor.description());
}

RgbdFrame synthetic_frame() {
  RgbdFrame f;
  f.depth.create(480, 640, CV_32FC1);
  f.rgb.create(480, 640, CV_8UC3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const bool box = std::abs(x - 320) < 60 && std::abs(y - 240) < 40;
      f.depth.at<float>(y, x) = u(rng) < 0.005f ? 0.0f : (box ? 0.62f : 0.7f) + 0.0001f * float(y);
      const uint8_t shade = uint8_t(box ? 200 : 90 + (x + y) % 60);
      f.rgb.at<cv::Vec3b>(y, x) = {shade, uint8_t(shade / 2), uint8_t(255 - shade)};
    }
  return f;
}

// The stages on state.range(0) threads: a pool of 2 is shared as the edge pipeline shares the network's.
void bm_preprocess(benchmark::State& state) {
  kernels::ThreadPool pool(int(state.range(0)));
  Preprocessor pre;
  const RgbdFrame frame = synthetic_frame();
  const CropWindow crop = centre_crop(480, 640);
  Tensor input;
  pre.run(frame, crop, input, &pool);
  for (auto _ : state) pre.run(frame, crop, input, &pool);
}

void bm_decode(benchmark::State& state) {
  // Maps with a few bumps, so peaks exist and the decoder does its full work.
  NetworkOutputs maps;
  maps.pos = Tensor({kSize, kSize}), maps.cos = Tensor({kSize, kSize}), maps.sin = Tensor({kSize, kSize}),
  maps.width = Tensor({kSize, kSize});
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const size_t i = size_t(y) * kSize + x;
      maps.pos.data[i] = 0.9f * std::exp(-((x - 100) * (x - 100) + (y - 90) * (y - 90)) / 200.0f) +
                         0.6f * std::exp(-((x - 160) * (x - 160) + (y - 150) * (y - 150)) / 300.0f);
      maps.cos.data[i] = 0.7f, maps.sin.data[i] = 0.3f, maps.width.data[i] = 0.2f;
    }
  kernels::ThreadPool pool(int(state.range(0)));
  GraspDecoder decoder;
  std::vector<Grasp> grasps;
  decoder.decode(maps, grasps, &pool);
  for (auto _ : state) decoder.decode(maps, grasps, &pool);
}

using bench::median;

void print_network_table(const std::vector<int>& channel_sizes) {
  std::printf(
      "\nwhole network through the executor: median ms / executed GMAC/s / %% of the vpdpbusd zmm peak measured "
      "alongside (1T %.0f, 2T %.0f GMAC/s) / × scalar\n",
      bench::median_peak(1), bench::median_peak(2));
  std::printf("%-6s %-11s %30s %30s\n", "C", "isa", "1 thread", "2 threads");
  for (int c : channel_sizes)
    for (kernels::Isa isa : kernels::available_isas()) {
      std::printf("%-6d %-11s", c, kernels::isa_name(isa));
      for (int t : {1, 2}) {
        auto it = network_seconds().find("C" + std::to_string(c) + "/" + kernels::isa_name(isa) + "/" +
                                         std::to_string(t));
        auto sc = network_seconds().find("C" + std::to_string(c) + "/scalar/" + std::to_string(t));
        if (it == network_seconds().end()) {
          std::printf(" %30s", "-");
          continue;
        }
        const double sec = median(it->second), g = double(bench::int8_executed_macs(c)) * 1e-9 / sec;  // executed MACs
        char cell[64];
        std::snprintf(cell, sizeof cell, "%7.2f %5.0f %3.0f%% %5.1fx", sec * 1e3, g,
                      100 * g / std::max(1.0, bench::median_peak(t)),
                      sc == network_seconds().end() ? 0.0 : median(sc->second) / sec);
        std::printf(" %30s", cell);
      }
      std::printf("\n");
    }
}

void print_layer_tables() {
  for (const auto& [key, t] : layer_times()) {
    const int threads = std::atoi(key.substr(key.find("threads:") + 8).c_str());
    const double peak = bench::median_peak(threads);
    std::printf("\nper layer, %s (medians over %zu frames; %% of the %.0f GMAC/s vpdpbusd peak)\n", key.c_str(),
                t.seconds.empty() ? size_t(0) : t.seconds[0].size(), peak);
    std::printf("%-12s %9s %9s %8s\n", "layer", "ms", "GMAC/s", "% peak");
    double total = 0;
    int64_t total_macs = 0;
    for (size_t i = 0; i < t.names.size(); ++i) {
      const double s = median(t.seconds[i]);
      total += s, total_macs += t.macs[i];
      const double g = double(t.macs[i]) * 1e-9 / s;
      std::printf("%-12s %9.3f %9.1f %8.1f\n", t.names[i].c_str(), s * 1e3, g, peak > 0 ? 100 * g / peak : 0.0);
    }
    const double g = double(total_macs) * 1e-9 / total;
    std::printf("%-12s %9.3f %9.1f %8.1f\n", "sum", total * 1e3, g, peak > 0 ? 100 * g / peak : 0.0);
    std::printf(
        "(executed %.2f GMAC per frame; the model as specified is %.2f GMAC, which the network lines divide by)\n",
        double(total_macs) * 1e-9, double(bench::network_macs(std::atoi(key.c_str() + 1))) * 1e-9);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> channel_sizes = {16, 32};
  bool with_scalar = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--channels=", 11) == 0) channel_sizes = {std::atoi(argv[i] + 11)};
    else if (std::strcmp(argv[i], "--no_scalar") == 0) with_scalar = false;
    else rest.push_back(argv[i]);
  }
  benchmark::RegisterBenchmark("stage/preprocess", bm_preprocess)
      ->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("stage/decode", bm_decode)
      ->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  for (int c : channel_sizes)
    for (kernels::Isa isa : kernels::available_isas()) {
      if (isa == kernels::Isa::scalar && !with_scalar) continue;
      for (int threads : {1, 2}) {
        const std::string suffix = "C" + std::to_string(c) + "/" + kernels::isa_name(isa) +
                                   "/threads:" + std::to_string(threads);
        auto* net = benchmark::RegisterBenchmark(("network/" + suffix).c_str(), bm_network, c, isa, threads)
                        ->UseRealTime()
                        ->Unit(benchmark::kMillisecond);
        if (isa == kernels::Isa::scalar) {
          net->Iterations(1)->Repetitions(1);
          continue;  // the scalar per-layer chain adds nothing the network line does not say
        }
        benchmark::RegisterBenchmark(("layers/" + suffix).c_str(), bm_layers, c, isa, threads)
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
      }
    }
  benchmark::AddCustomContext("cpu_features", kernels::describe_cpu_features());
  int n = int(rest.size());
  grconv::bench::run_benchmarks(n, rest.data());
  print_network_table(channel_sizes);
  print_layer_tables();
  return 0;
}
