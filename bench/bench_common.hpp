#pragma once
// Shared by the bench_* programs: default to medians over repetitions, and the measured machine peak that
// every line's "% of peak" divides by.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench/peak/peak.hpp"
#include "kernels/threading/thread_pool.hpp"

namespace grconv::bench {

// Adds --benchmark_repetitions=5, --benchmark_report_aggregates_only=true and
// --benchmark_enable_random_interleaving=true unless the command line already chose: every line is a median
// (mean/stddev/cv beside it), and the repetitions of all benchmarks are interleaved in random order, so on a
// machine whose speed drifts (a shared VM: its clock and its neighbours change by tens of percent within
// minutes) every configuration samples the same conditions and their ratios stay meaningful.
inline std::vector<char*> with_default_flags(int argc, char** argv) {
  static std::string reps = "--benchmark_repetitions=5";
  static std::string aggregates = "--benchmark_report_aggregates_only=true";
  static std::string interleave = "--benchmark_enable_random_interleaving=true";
  std::vector<char*> args(argv, argv + argc);
  bool has_reps = false, has_aggr = false, has_interleave = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--benchmark_repetitions", 23) == 0) has_reps = true;
    if (std::strncmp(argv[i], "--benchmark_report_aggregates_only", 34) == 0 ||
        std::strncmp(argv[i], "--benchmark_display_aggregates_only", 35) == 0)
      has_aggr = true;
    if (std::strncmp(argv[i], "--benchmark_enable_random_interleaving", 38) == 0) has_interleave = true;
  }
  if (!has_reps) args.push_back(reps.data());
  if (!has_aggr) args.push_back(aggregates.data());
  if (!has_interleave) args.push_back(interleave.data());
  return args;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The int8 peak of the machine (vpdpbusd zmm where the CPU has it, else the best int8 loop it has) for a
// thread count, measured NOW (about 30 ms): each benchmark measures it right after its own timed loop and
// divides by that, because this machine's speed drifts. Every measurement is also kept per thread count, for
// the summary tables.
struct MachinePeak {
  const char* loop = "none";
  double gmac_per_s = 0;
};

inline std::map<int, std::vector<double>>& peak_samples() {
  static std::map<int, std::vector<double>> m;
  return m;
}

inline MachinePeak machine_int8_peak(int threads) {
  MachinePeak peak;
  for (PeakLoop loop : {PeakLoop::vnni_zmm, PeakLoop::vnni_ymm, PeakLoop::maddubs_ymm}) {
    if (!peak_loop_available(loop)) continue;
    kernels::ThreadPool pool(threads);
    peak.loop = peak_loop_info(loop).name;
    peak.gmac_per_s = measure_peak(loop, pool, 0.01, 3);
    peak_samples()[threads].push_back(peak.gmac_per_s);
    break;
  }
  return peak;
}

// Median of the peaks measured so far for a thread count (0 when none).
inline double median_peak(int threads) {
  auto it = peak_samples().find(threads);
  return it == peak_samples().end() ? 0 : median(it->second);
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
