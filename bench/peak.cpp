// bench_peak: what one core (and both) can issue — vpdpbusd zmm/ymm, the AVX2 int8 triple, fp32 FMA — on
// 1 and 2 threads. The other suites divide by these numbers.
#include <benchmark/benchmark.h>

#include <atomic>
#include <string>

#include "bench/bench_common.hpp"
#include "kernels/cpu/cpu_features.hpp"
#include "bench/peak/peak.hpp"
#include "kernels/threading/thread_pool.hpp"

namespace {

using namespace grconv::kernels;
using namespace grconv::bench;

void bm_peak(benchmark::State& state, PeakLoop loop, int threads) {
  const PeakLoopInfo& info = peak_loop_info(loop);
  if (!peak_loop_available(loop)) {
    state.SkipWithError((std::string(info.name) + " is not built or not supported by this CPU").c_str());
    return;
  }
  ThreadPool pool(threads);
  constexpr uint64_t kBlocks = uint64_t{1} << 18;  // ≈ 0.5 ms per thread and iteration
  run_peak_loop(loop, kBlocks);                    // warm the vector units up to their full clock
  double ops = 0;
  for (auto _ : state) {
    std::atomic<uint64_t> done{0};
    pool.parallel_for(threads, [&](int, int) { done.fetch_add(run_peak_loop(loop, kBlocks)); });
    ops += static_cast<double>(done.load());
  }
  const std::string unit = std::string("G") + info.unit + "/s";
  state.counters[unit] = benchmark::Counter(ops * 1e-9, benchmark::Counter::kIsRate);
  state.counters[unit + "/thread"] = benchmark::Counter(ops * 1e-9 / threads, benchmark::Counter::kIsRate);
}

}  // namespace

int main(int argc, char** argv) {
  for (const PeakLoopInfo& info : peak_loops())
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark((std::string("peak/") + info.name + "/threads:" + std::to_string(threads)).c_str(),
                                   bm_peak, info.loop, threads)
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
  benchmark::AddCustomContext("cpu_features", describe_cpu_features());
  grconv::bench::run_benchmarks(argc, argv);
  return 0;
}
