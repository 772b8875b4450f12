// bench_kernels: every int8 kernel of every available ISA (scalar reference included) on the real GR-ConvNet
// layer shapes (C = 16 and C = 32, 224×224 input), on 1 and 2 threads split by output rows as the executor
// splits them. Each line: median ms, GMAC/s, and % of the vpdpbusd zmm peak measured right after that
// repetition on the same threads; repetitions are interleaved (bench_common.hpp). A summary table at the end
// adds the speed-up over the scalar reference measured in the same run and the network total.
// When CMake found XNNPACK (GRCONV_HAVE_XNNPACK), its QS8 operators run the same layer shapes on the same thread
// counts in the same run (xnnpack/C<c>/<layer>/threads:N, interleaved with ours; bench/xnnpack_peer.hpp), and a
// second table gives XNNPACK's ms beside ours (the fastest ISA built) and our speed-up.
//
//   bench_kernels [--benchmark_filter=C32/conv6] [--channels=16|32] [--no_scalar] [--no_xnnpack]
//                 [--tasks_per_thread=4]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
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
#include "kernels/cpu/cpu_features.hpp"
#include "kernels/int8/dispatch.hpp"
#include "kernels/threading/thread_pool.hpp"
#ifdef GRCONV_HAVE_XNNPACK
#include "bench/xnnpack_peer.hpp"
#endif

namespace {

using namespace grconv;
namespace k8 = kernels::int8;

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

// An activation with halo and guard bytes, as the executor lays it out.
struct Activation {
  std::unique_ptr<AlignedBuffer> buffer;
  k8::ActivationView view;
  Activation(int h, int w, int c, int halo, int32_t zp, std::mt19937& rng) {
    view.h = h, view.w = w, view.c = c, view.halo = halo, view.zero_point = zp;
    view.pixel_stride = k8::channel_stride(c);
    view.row_stride = int64_t(w + 2 * halo) * view.pixel_stride;
    const size_t body = size_t(view.row_stride) * size_t(h + 2 * halo);
    buffer = std::make_unique<AlignedBuffer>(body + 2 * k8::kActivationGuardBytes);
    std::memset(buffer->get() + k8::kActivationGuardBytes, zp, body);
    view.data = buffer->get() + k8::kActivationGuardBytes + int64_t(halo) * view.row_stride +
                int64_t(halo) * view.pixel_stride;
    std::uniform_int_distribution<int> d(0, 255);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int ch = 0; ch < c; ++ch) view.pixel(y, x)[ch] = uint8_t(d(rng));
  }
};

int kTasksPerThread = 4;  // --tasks_per_thread=N: how finely a layer is split (the executor uses 4)

k8::ConvGeometry geometry_of(const bench::LayerShape& l) {
  k8::ConvGeometry g;
  g.in_h = l.in_h, g.in_w = l.in_w, g.in_c = l.in_channels;
  g.out_h = l.out_h, g.out_w = l.out_w, g.out_c = l.out_channels;
  g.kernel = l.kernel, g.stride = l.stride, g.pad_top = g.pad_left = l.padding;
  return g;
}

// One layer, packed for one ISA, with its input/output tensors: run(threads) computes it once.
struct LayerRun {
  bench::LayerShape shape;
  k8::ConvGeometry g;
  const k8::Int8Kernels* table;
  bool transposed, heads, residual;
  std::vector<int8_t> weights;
  std::vector<int32_t> bias, multiplier, shift;
  std::vector<float> scale;
  std::unique_ptr<AlignedBuffer> packed, scratch;
  std::unique_ptr<Activation> in, out, res;
  std::vector<float> planes_storage;
  k8::FloatPlanes planes;
  k8::OutputStage stage;
  size_t scratch_per_thread = 0;

  LayerRun(const bench::LayerShape& s, const k8::Int8Kernels& t, int max_threads) : shape(s), table(&t) {
    g = geometry_of(s);
    transposed = s.transposed && s.stride > 1;  // conv6 (stride-1 transpose) runs as a plain convolution
    if (s.transposed && s.stride == 1) g.pad_top = g.pad_left = s.kernel - 1 - s.padding;
    heads = s.name == "heads";
    residual = s.residual_add;
    std::mt19937 rng(42);
    std::uniform_int_distribution<int> w(-127, 127);
    weights.resize(size_t(g.out_c) * g.kernel * g.kernel * g.in_c);
    for (auto& v : weights) v = int8_t(w(rng));
    for (int o = 0; o < g.out_c; ++o) {
      bias.push_back(int32_t(rng() % 20000) - 10000);
      multiplier.push_back(int32_t(1u << 30) + int32_t(rng() % (1u << 30)));
      shift.push_back(-14);
      scale.push_back(1e-4f);
    }
    k8::ConvParams p;
    p.weights = weights.data(), p.bias = bias.data(), p.multiplier = multiplier.data(), p.shift = shift.data();
    p.output_scale = scale.data(), p.input_zero_point = 3;
    const k8::ConvOp& op = transposed ? t.conv_transpose : t.conv;
    const size_t packed_size = heads ? t.heads.packed_size(g) : op.packed_size(g);
    packed = std::make_unique<AlignedBuffer>(packed_size);
    if (heads) t.heads.pack(g, p, packed->get());
    else op.pack(g, p, packed->get());
    scratch_per_thread = (heads ? t.heads.scratch_size(g) : op.scratch_size(g)) + 64;
    scratch_per_thread = (scratch_per_thread + 63) / 64 * 64;
    scratch = std::make_unique<AlignedBuffer>(scratch_per_thread * size_t(max_threads));
    in = std::make_unique<Activation>(g.in_h, g.in_w, g.in_c, k8::input_halo(g, transposed), 3, rng);
    out = std::make_unique<Activation>(g.out_h, g.out_w, g.out_c, 1, 0, rng);
    stage.zero_point = 0, stage.clamp_min = 0, stage.clamp_max = 255;
    if (residual) {
      res = std::make_unique<Activation>(g.out_h, g.out_w, g.out_c, 1, 7, rng);
      stage.residual = &res->view;
      stage.residual_multiplier = 1 << 30;
      stage.residual_shift = 8;
    }
    if (heads) {
      planes_storage.resize(size_t(g.out_c) * g.out_h * g.out_w);
      planes.row_stride = g.out_w;
      for (int o = 0; o < g.out_c; ++o) planes.planes[o] = planes_storage.data() + size_t(o) * g.out_h * g.out_w;
    }
  }

  void run(kernels::ThreadPool& pool) {
    const int rows = g.out_h;
    const int tasks = pool.threads() == 1 ? 1 : std::min(rows, pool.threads() * kTasksPerThread);
    const k8::ConvOp& op = transposed ? table->conv_transpose : table->conv;
    pool.parallel_for(tasks, [&](int task, int worker) {
      const int r0 = int(int64_t(rows) * task / tasks), r1 = int(int64_t(rows) * (task + 1) / tasks);
      void* s = scratch->get() + scratch_per_thread * size_t(worker);
      if (heads) table->heads.run(g, packed->get(), in->view, planes, r0, r1, s);
      else op.run(g, packed->get(), in->view, stage, out->view, r0, r1, s);
    });
  }
};

// Seconds per run of every repetition, by "C<c>/<layer>/<isa>/<threads>", for the summary table.
std::map<std::string, std::vector<double>>& run_seconds() {
  static std::map<std::string, std::vector<double>> m;
  return m;
}

std::string key_of(int channels, const std::string& layer, kernels::Isa isa, int threads) {
  return "C" + std::to_string(channels) + "/" + layer + "/" + kernels::isa_name(isa) + "/" + std::to_string(threads);
}

void bm_layer(benchmark::State& state, bench::LayerShape shape, int channels, kernels::Isa isa, int threads) {
  const k8::Int8Kernels* table = nullptr;
  try {
    table = &k8::int8_kernels(isa);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  kernels::ThreadPool pool(threads);
  LayerRun layer(shape, *table, threads);
  layer.run(pool);  // warm-up: caches, page faults
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) layer.run(pool);
  const double seconds_per_run = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                                 double(state.iterations());
  run_seconds()[key_of(channels, shape.name, isa, threads)].push_back(seconds_per_run);
  const double macs = double(shape.macs);
  state.counters["GMAC/s"] = benchmark::Counter(macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  const double peak = bench::machine_int8_peak(threads).gmac_per_s;  // right now, on the same threads
  state.counters["peak_GMAC/s"] = peak;
  if (peak > 0) state.counters["pct_peak"] = 100.0 * macs * 1e-9 / seconds_per_run / peak;
  // The microkernel that ran and its tile (the table's name), e.g. conv_u8s8_16c__avx512vnni.
  state.SetLabel(layer.transposed ? table->conv_transpose.name : layer.heads ? table->heads.name : table->conv.name);
}

// The peer's runs share run_seconds(), under the ISA name "xnnpack".
std::string peer_key_of(int channels, const std::string& layer, int threads) {
  return "C" + std::to_string(channels) + "/" + layer + "/xnnpack/" + std::to_string(threads);
}

#ifdef GRCONV_HAVE_XNNPACK
void bm_xnnpack(benchmark::State& state, bench::LayerShape shape, int channels, int threads) {
  std::unique_ptr<bench::XnnpackLayer> layer;
  try {
    layer = std::make_unique<bench::XnnpackLayer>(shape, threads);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  layer->run();  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) layer->run();
  const double seconds_per_run = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                                 double(state.iterations());
  run_seconds()[peer_key_of(channels, shape.name, threads)].push_back(seconds_per_run);
  const double macs = double(shape.macs);
  state.counters["GMAC/s"] = benchmark::Counter(macs * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  const double peak = bench::machine_int8_peak(threads).gmac_per_s;
  state.counters["peak_GMAC/s"] = peak;
  if (peak > 0) state.counters["pct_peak"] = 100.0 * macs * 1e-9 / seconds_per_run / peak;
  state.SetLabel(layer->description());
}
#endif

// Per channel size and thread count: XNNPACK's median ms per layer beside ours (the fastest ISA built, same run),
// our speed-up, and the network as the sum of its layers (res1 stands for all five blocks). Nothing when the
// peer did not run.
void print_peer_summary(const std::vector<int>& channel_sizes, kernels::Isa ours) {
  bool any = false;
  for (const auto& [key, v] : run_seconds()) any = any || key.find("/xnnpack/") != std::string::npos;
  if (!any) return;
  for (int c : channel_sizes) {
    std::printf("\nC = %d: XNNPACK QS8 (same run) vs ours (%s): median ms / GMAC/s / our speed-up\n", c,
                kernels::isa_name(ours));
    std::printf("%-11s", "layer");
    for (int t : {1, 2})
      std::printf(" %14s %14s %8s", ("xnnpack " + std::to_string(t) + "T").c_str(),
                  ("ours " + std::to_string(t) + "T").c_str(), "x");
    std::printf("\n");
    double peer_total[3] = {0, 0, 0}, our_total[3] = {0, 0, 0};
    bool complete[3] = {true, true, true};
    int64_t total_macs = 0;
    for (const auto& l : bench::grconv_layers(c)) {
      const bool res = l.name.rfind("res", 0) == 0;
      total_macs += l.macs;
      if (res && l.name.rfind("res1.", 0) != 0) continue;
      std::printf("%-11s", l.name.c_str());
      for (int t : {1, 2}) {
        auto p = run_seconds().find(peer_key_of(c, l.name, t));
        auto o = run_seconds().find(key_of(c, l.name, ours, t));
        if (p == run_seconds().end() || o == run_seconds().end()) {
          complete[t] = false;
          std::printf(" %14s %14s %8s", "-", "-", "-");
          continue;
        }
        const double ps = bench::median(p->second), os = bench::median(o->second);
        peer_total[t] += ps * (res ? 5 : 1), our_total[t] += os * (res ? 5 : 1);
        char a[32], b[32];
        std::snprintf(a, sizeof a, "%7.3f %6.0f", ps * 1e3, double(l.macs) * 1e-9 / ps);
        std::snprintf(b, sizeof b, "%7.3f %6.0f", os * 1e3, double(l.macs) * 1e-9 / os);
        std::printf(" %14s %14s %7.1fx", a, b, ps / os);
      }
      std::printf("\n");
    }
    std::printf("%-11s", "network");
    for (int t : {1, 2}) {
      if (!complete[t]) {
        std::printf(" %14s %14s %8s", "-", "-", "-");
        continue;
      }
      char a[32], b[32];
      std::snprintf(a, sizeof a, "%7.2f %6.0f", peer_total[t] * 1e3, double(total_macs) * 1e-9 / peer_total[t]);
      std::snprintf(b, sizeof b, "%7.2f %6.0f", our_total[t] * 1e3, double(total_macs) * 1e-9 / our_total[t]);
      std::printf(" %14s %14s %7.1fx", a, b, peer_total[t] / our_total[t]);
    }
    std::printf("\n");
  }
}

// Per channel size: one row per layer, for every ISA × thread count: median ms, GMAC/s, % of the median
// peak measured during the run on that thread count, speed-up over scalar; then the network as the sum of
// its layers (res1's shape stands for all five residual blocks).
void print_summary(const std::vector<int>& channel_sizes, const std::vector<kernels::Isa>& isas) {
  for (int c : channel_sizes) {
    const auto layers = bench::grconv_layers(c);
    std::printf(
        "\nC = %d: median ms / GMAC/s / %% of the vpdpbusd zmm peak measured alongside (1T %.0f, 2T %.0f GMAC/s) "
        "/ × scalar\n",
        c, bench::median_peak(1), bench::median_peak(2));
    std::printf("%-11s", "layer");
    for (kernels::Isa isa : isas)
      for (int t : {1, 2})
        std::printf(" %30s", (std::string(kernels::isa_name(isa)) + " " + std::to_string(t) + "T").c_str());
    std::printf("\n");
    std::map<std::pair<kernels::Isa, int>, double> total;
    std::map<std::pair<kernels::Isa, int>, bool> complete;
    int64_t total_macs = 0;
    for (const auto& l : layers) {
      const bool res = l.name.rfind("res", 0) == 0;
      if (res && l.name.rfind("res1.", 0) != 0) {
        total_macs += l.macs;
        continue;
      }
      total_macs += l.macs;
      std::printf("%-11s", l.name.c_str());
      for (kernels::Isa isa : isas)
        for (int t : {1, 2}) {
          auto it = run_seconds().find(key_of(c, l.name, isa, t));
          if (it == run_seconds().end()) {
            std::printf(" %30s", "-");
            complete[{isa, t}] = false;
            continue;
          }
          if (!complete.count({isa, t})) complete[{isa, t}] = true;
          const double sec = bench::median(it->second), g = double(l.macs) * 1e-9 / sec;
          total[{isa, t}] += sec * (res ? 5 : 1);
          auto sc = run_seconds().find(key_of(c, l.name, kernels::Isa::scalar, t));
          const double x = sc == run_seconds().end() ? 0 : bench::median(sc->second) / sec;
          char cell[64];
          std::snprintf(cell, sizeof cell, "%7.3f %5.0f %3.0f%% %5.1fx", sec * 1e3, g,
                        100 * g / std::max(1.0, bench::median_peak(t)), x);
          std::printf(" %30s", cell);
        }
      std::printf("\n");
    }
    std::printf("%-11s", "network");
    for (kernels::Isa isa : isas)
      for (int t : {1, 2}) {
        if (!complete[{isa, t}]) {
          std::printf(" %30s", "-");
          continue;
        }
        const double sec = total[{isa, t}], g = double(total_macs) * 1e-9 / sec;
        const double x = complete[{kernels::Isa::scalar, t}] ? total[{kernels::Isa::scalar, t}] / sec : 0;
        char cell[64];
        std::snprintf(cell, sizeof cell, "%7.2f %5.0f %3.0f%% %5.1fx", sec * 1e3, g,
                      100 * g / std::max(1.0, bench::median_peak(t)), x);
        std::printf(" %30s", cell);
      }
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> channel_sizes = {16, 32};
  bool with_scalar = true, with_xnnpack = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--channels=", 11) == 0) channel_sizes = {std::atoi(argv[i] + 11)};
    else if (std::strcmp(argv[i], "--no_scalar") == 0) with_scalar = false;
    else if (std::strcmp(argv[i], "--no_xnnpack") == 0) with_xnnpack = false;
    else if (std::strncmp(argv[i], "--tasks_per_thread=", 19) == 0)
      kTasksPerThread = std::max(1, std::atoi(argv[i] + 19));
    else rest.push_back(argv[i]);
  }
  std::vector<kernels::Isa> isas;  // the dispatch table's rows this CPU runs, slowest first
  for (const k8::Int8Kernels* set : k8::built_kernel_sets())
    if (kernels::isa_supported_by_cpu(set->isa) && (set->isa != kernels::Isa::scalar || with_scalar))
      isas.push_back(set->isa);
  for (int c : channel_sizes) {
    const auto layers = bench::grconv_layers(c);
    for (const auto& l : layers) {
      if (l.name.rfind("res", 0) == 0 && l.name.rfind("res1.", 0) != 0) continue;  // res2..res5 = res1
      for (kernels::Isa isa : isas)
        for (int threads : {1, 2}) {
          const std::string name = "kernels/C" + std::to_string(c) + "/" + l.name + "/" + kernels::isa_name(isa) +
                                   "/threads:" + std::to_string(threads);
          auto* b = benchmark::RegisterBenchmark(name.c_str(), bm_layer, l, c, isa, threads)
                        ->UseRealTime()
                        ->Unit(benchmark::kMillisecond);
          if (isa == kernels::Isa::scalar) b->Iterations(1)->Repetitions(1);
        }
#ifdef GRCONV_HAVE_XNNPACK
      if (with_xnnpack)
        for (int threads : {1, 2}) {
          const std::string name = "xnnpack/C" + std::to_string(c) + "/" + l.name +
                                   "/threads:" + std::to_string(threads);
          benchmark::RegisterBenchmark(name.c_str(), bm_xnnpack, l, c, threads)
              ->UseRealTime()
              ->Unit(benchmark::kMillisecond);
        }
#endif
    }
  }
#ifndef GRCONV_HAVE_XNNPACK
  if (with_xnnpack)
    std::fprintf(stderr, "bench_kernels: built without XNNPACK (libxnnpack-dev + libpthreadpool-dev): no peer\n");
#endif
  benchmark::AddCustomContext("cpu_features", kernels::describe_cpu_features());
  int n = int(rest.size());
  grconv::bench::run_benchmarks(n, rest.data());
  print_summary(channel_sizes, isas);
  if (!isas.empty()) print_peer_summary(channel_sizes, isas.back());
  return 0;
}
