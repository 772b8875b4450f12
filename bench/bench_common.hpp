#pragma once
// Shared by the bench_* programs: default to medians over repetitions, and the measured machine peak that
// every line's "% of peak" divides by.
#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "kernels/cpu/peak.hpp"
#include "kernels/threading/thread_pool.hpp"

namespace grconv::bench {

// Adds --benchmark_repetitions=5 and --benchmark_report_aggregates_only=true unless the command line already
// chose, so every line is a median (mean/stddev/cv beside it) by default.
inline std::vector<char*> with_default_flags(int argc, char** argv) {
  static std::string reps = "--benchmark_repetitions=5";
  static std::string aggregates = "--benchmark_report_aggregates_only=true";
  std::vector<char*> args(argv, argv + argc);
  bool has_reps = false, has_aggr = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--benchmark_repetitions", 23) == 0) has_reps = true;
    if (std::strncmp(argv[i], "--benchmark_report_aggregates_only", 34) == 0 ||
        std::strncmp(argv[i], "--benchmark_display_aggregates_only", 35) == 0)
      has_aggr = true;
  }
  if (!has_reps) args.push_back(reps.data());
  if (!has_aggr) args.push_back(aggregates.data());
  return args;
}

// The int8 peak of the machine (vpdpbusd zmm when this CPU has it, else the best int8 loop it has) for a
// thread count, measured once per process.
struct MachinePeak {
  const char* loop = "none";
  double gmac_per_s = 0;
};

inline MachinePeak machine_int8_peak(int threads) {
  static std::map<int, MachinePeak> cache;
  auto it = cache.find(threads);
  if (it != cache.end()) return it->second;
  MachinePeak peak;
  for (kernels::PeakLoop loop :
       {kernels::PeakLoop::vnni_zmm, kernels::PeakLoop::vnni_ymm, kernels::PeakLoop::maddubs_ymm}) {
    if (!kernels::peak_loop_available(loop)) continue;
    kernels::ThreadPool pool(threads);
    peak.loop = kernels::peak_loop_info(loop).name;
    peak.gmac_per_s = kernels::measure_peak(loop, pool, 0.03, 5);
    break;
  }
  cache[threads] = peak;
  return peak;
}

inline void run_benchmarks(int argc, char** argv) {
  std::vector<char*> args = with_default_flags(argc, argv);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}

}  // namespace grconv::bench
