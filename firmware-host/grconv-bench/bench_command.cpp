// grconv-bench (also `grconv bench`): times the three stages of a frame (preprocess a 640×480 RGB-D frame, the network,
// grasp decoding) over many frames and reports medians and p99 against the 20 ms budget, the network's GMAC/s and the
// measured int8 peak of this machine for the same thread count (docs/contract.md, "Programs"):
//   grconv-bench [--model MODEL | --channels C] [--threads N] [--isa ISA] [--frames N] [--json OUT]
//   grconv-bench --list-isas
// It links the runtime only, so it ships in the edge package next to grconv-edge.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <cstdlib>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "bench/layer_shapes.hpp"
#include "bench/peak/peak.hpp"
#include "bench/random_int8_model.hpp"
#include "grconv-bench/bench_command.hpp"
#include "kernels/cpu/cpu_features.hpp"
#include "kernels/threading/realtime.hpp"
#include "kernels/threading/thread_pool.hpp"
#include "model/base/error.hpp"
#include "model/runtime/decode/grasp_decoder.hpp"
#include "model/runtime/preprocess/preprocess.hpp"
#include "model/runtime/quant/int8_network.hpp"
#include "model/runtime/network.hpp"
#include "model/base/paths.hpp"

namespace grconv::cli {
namespace {

constexpr double kBudgetMs = 20.0;

struct BenchArgs {
  std::string model, isa = "auto", json;
  int channels = 0, threads = 1, frames = 200, warmup = 10;
  int realtime = 0;  // > 0: SCHED_FIFO priority of the frame threads, memory locked
  double rate = 0;   // > 0: timed frames start at this rate (Hz), as a camera delivers them; 0 = back to back
  bool list_isas = false;
};

// A plausible tabletop frame: a plane at 0.7 m with a few boxes, 0.5 % missing depth (so inpainting runs as it
// does on Cornell data), a shaded colour image. Deterministic.
RgbdFrame synthetic_frame(int height = 480, int width = 640) {
  RgbdFrame f;
  f.depth.create(height, width, CV_32FC1);
  f.rgb.create(height, width, CV_8UC3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float d = 0.7f + 0.0001f * float(y);
      const bool box = (std::abs(x - 320) < 60 && std::abs(y - 240) < 40) ||
                       (std::abs(x - 250) < 25 && std::abs(y - 200) < 50);
      if (box) d -= 0.08f;
      if (u(rng) < 0.005f) d = 0.0f;
      f.depth.at<float>(y, x) = d;
      const uint8_t shade = uint8_t(box ? 200 : 90 + (x + y) % 60);
      f.rgb.at<cv::Vec3b>(y, x) = {shade, uint8_t(shade / 2 + (x % 7)), uint8_t(255 - shade)};
    }
  return f;
}

struct StageStats {
  double median_ms = 0, p99_ms = 0, p999_ms = 0, max_ms = 0;
};

StageStats stats(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  StageStats s;
  const size_t n = ms.size();
  auto rank = [&](double q) { return ms[std::min(n - 1, size_t(std::ceil(q * double(n))) - 1)]; };  // nearest rank
  s.median_ms = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
  s.p99_ms = rank(0.99);
  s.p999_ms = rank(0.999);
  s.max_ms = ms.back();
  return s;
}

// What the process did during one frame, from getrusage: page faults and context switches are the usual
// causes of a slow frame on a CPU (a fault stalls a thread; an involuntary switch means another task took its
// core; a voluntary one, a worker that went to sleep and had to be woken).
struct FrameEvents {
  long faults = 0, voluntary_switches = 0, involuntary_switches = 0;
};

rusage usage_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u;
}

FrameEvents events_between(const rusage& a, const rusage& b) {
  return {(b.ru_minflt - a.ru_minflt) + (b.ru_majflt - a.ru_majflt), b.ru_nvcsw - a.ru_nvcsw,
          b.ru_nivcsw - a.ru_nivcsw};
}

// The frames at or above the p99 of the total against all frames: how many of each had a fault or a switch.
nlohmann::json tail_report(const std::vector<double>& total_ms, const std::vector<FrameEvents>& events,
                           const StageStats& total) {
  auto share = [&](bool tail_only, auto has) {
    size_t n = 0, with = 0;
    for (size_t i = 0; i < total_ms.size(); ++i) {
      if (tail_only && total_ms[i] < total.p99_ms) continue;
      ++n;
      with += has(events[i]) ? 1 : 0;
    }
    return n ? double(with) / double(n) : 0.0;
  };
  auto faulted = [](const FrameEvents& e) { return e.faults > 0; };
  auto preempted = [](const FrameEvents& e) { return e.involuntary_switches > 0; };
  auto slept = [](const FrameEvents& e) { return e.voluntary_switches > 0; };
  long faults = 0, voluntary = 0, involuntary = 0;
  for (const FrameEvents& e : events)
    faults += e.faults, voluntary += e.voluntary_switches, involuntary += e.involuntary_switches;
  return {{"p99_over_median", total.median_ms > 0 ? total.p99_ms / total.median_ms : 0.0},
          {"page_faults", faults},
          {"voluntary_switches", voluntary},
          {"involuntary_switches", involuntary},
          {"share_with_page_faults", {{"all", share(false, faulted)}, {"tail", share(true, faulted)}}},
          {"share_preempted", {{"all", share(false, preempted)}, {"tail", share(true, preempted)}}},
          {"share_with_sleeps", {{"all", share(false, slept)}, {"tail", share(true, slept)}}}};
}

std::unique_ptr<Network> make_network(const BenchArgs& args, std::string& source) {
  if (!args.model.empty() && args.channels > 0) throw Error("bench: give --model or --channels, not both");
  const NetworkOptions options{args.isa, args.threads};
  if (args.channels > 0) {
    source = "random int8 weights, C = " + std::to_string(args.channels);
    return std::make_unique<quant::Int8Network>(bench::random_int8_model(args.channels), options);
  }
  std::string path = args.model;
  if (path.empty()) {
    path = default_model_path();
    if (!std::filesystem::exists(path))
      throw Error("bench: no --model given and the bundled default model " + path +
                  " is missing (pass --model MODEL, or --channels C to time random int8 weights)");
  }
  source = path;
  return load_network(path, options);
}

void run_bench(const BenchArgs& args) {
  std::string source;
  std::unique_ptr<Network> network = make_network(args, source);
  const Architecture arch = network->arch();

  PreprocessOptions pre_options;
  pre_options.mode = input_mode_for_channels(arch.input_channels);
  Preprocessor preprocess(pre_options);
  GraspDecoder decoder;
  const RgbdFrame frame = synthetic_frame();
  const CropWindow crop = centre_crop(frame.depth.rows, frame.depth.cols, pre_options.output_size);
  Tensor input;
  NetworkOutputs outputs;
  std::vector<Grasp> grasps;
  kernels::ThreadPool* stage_pool = network->thread_pool();  // as the edge pipeline shares it

  using clock = std::chrono::steady_clock;
  auto ms_since = [](clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(clock::now() - t0).count();
  };
  // Process CPU time of the network stage (all threads, spinning included): when the wall time is far above
  // cpu / threads, other work was sharing the cores, and the report says so.
  auto process_cpu_ms = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  };
  double load_before[1] = {0};
  if (getloadavg(load_before, 1) != 1) load_before[0] = -1;
  std::vector<double> pre_ms, net_ms, dec_ms, total_ms, net_cpu_ms;
  std::vector<FrameEvents> frame_events;
  pre_ms.reserve(size_t(args.frames)), net_ms.reserve(size_t(args.frames)), dec_ms.reserve(size_t(args.frames));
  total_ms.reserve(size_t(args.frames)), net_cpu_ms.reserve(size_t(args.frames));
  frame_events.reserve(size_t(args.frames));
  // The machine's int8 peak is sampled every 25 frames on the same threads (this machine's speed drifts: a
  // peak from another moment would not be comparable); its median is the denominator of pct_of_peak.
  kernels::ThreadPool pool(args.threads);
  bench::PeakLoop machine_loop_id = bench::PeakLoop::vnni_zmm;
  bool have_machine_loop = false;
  for (bench::PeakLoop loop : {bench::PeakLoop::vnni_zmm, bench::PeakLoop::vnni_ymm, bench::PeakLoop::maddubs_ymm})
    if (bench::peak_loop_available(loop)) {
      machine_loop_id = loop, have_machine_loop = true;
      break;
    }
  std::string scheduling = kernels::describe(kernels::thread_scheduling(pthread_self()));
  if (args.realtime > 0) {
    // As `grconv-edge --realtime`: this thread (worker 0) and every worker, before any frame is timed.
    try {
      kernels::lock_memory();
      kernels::make_thread_realtime(pthread_self(), args.realtime);
      if (stage_pool) kernels::make_pool_realtime(*stage_pool, args.realtime);
      kernels::make_pool_realtime(pool, args.realtime);
    } catch (const std::runtime_error& e) {
      throw Error(std::string("--realtime: ") + e.what());
    }
    scheduling = kernels::describe(kernels::thread_scheduling(pthread_self())) + ", memory locked";
  }
  std::vector<double> peak_samples;
  const bool progress = isatty(fileno(stderr));
  // Warm-up: --warmup frames and at least one second (a freshly loaded OpenBLAS, which OpenCV pulls in, spins
  // a thread for about half a second after start-up: frames timed then would share a core with it).
  double a = 0, b = 0, b_cpu = 0, c = 0;  // one frame's stage times (ms) and the network's process CPU time
  auto run_frame = [&] {
    const auto t0 = clock::now();
    preprocess.run(frame, crop, input, stage_pool);
    a = ms_since(t0);
    const double cpu0 = process_cpu_ms();
    const auto t1 = clock::now();
    network->run(input, outputs);
    b = ms_since(t1);
    b_cpu = process_cpu_ms() - cpu0;
    const auto t2 = clock::now();
    decoder.decode(outputs, grasps, stage_pool);
    c = ms_since(t2);
  };
  const auto warm_start = clock::now();
  for (int i = 0; i < args.warmup || (args.warmup > 0 && ms_since(warm_start) < 1000.0); ++i) run_frame();
  // Camera pacing (--rate): frame n starts at start + n / rate, or at once when the previous one overran. The
  // stage times do not include the wait; a node between frames sleeps the same way.
  const auto period = std::chrono::duration_cast<clock::duration>(
      std::chrono::duration<double>(args.rate > 0 ? 1.0 / args.rate : 0.0));
  auto next_start = clock::now();
  for (int timed = 0; timed < args.frames; ++timed) {
    if (args.rate > 0) {
      std::this_thread::sleep_until(next_start);
      next_start = std::max(next_start + period, clock::now());
    }
    const rusage before = usage_now();
    run_frame();
    frame_events.push_back(events_between(before, usage_now()));
    if (have_machine_loop && timed % 25 == 0)
      peak_samples.push_back(bench::measure_peak(machine_loop_id, pool, 0.01, 3));
    pre_ms.push_back(a), net_ms.push_back(b), dec_ms.push_back(c), total_ms.push_back(a + b + c);
    net_cpu_ms.push_back(b_cpu);
    if (progress && (timed + 1) % 20 == 0) std::fprintf(stderr, "\rbench: %d/%d frames", timed + 1, args.frames);
  }
  if (progress) std::fprintf(stderr, "\n");

  const StageStats pre = stats(pre_ms), net = stats(net_ms), dec = stats(dec_ms), tot = stats(total_ms);

  // The int8 peak of this machine (median of the samples) and of the ISA that ran (measured now).
  const double machine_peak = peak_samples.empty() ? 0.0 : stats(peak_samples).median_ms;
  const std::string machine_loop = have_machine_loop ? bench::peak_loop_info(machine_loop_id).name : "none";
  double isa_peak = 0;
  std::string isa = "float32";
  const std::string description = network->description();
  if (description.rfind("int8 ", 0) == 0) isa = description.substr(5, description.find(' ', 5) - 5);
  // GMAC/s and % of peak count the MACs that run (the int8 executor composes conv6 ∘ heads); the model as
  // specified (the peers' convention) is reported beside them.
  const double model_gmacs = double(bench::network_macs(arch.channels, arch.input_channels, pre_options.output_size)) *
                             1e-9;
  const double gmacs =
      isa == "float32"
          ? model_gmacs
          : double(bench::int8_executed_macs(arch.channels, arch.input_channels, pre_options.output_size)) * 1e-9;
  const double gmac_per_s = gmacs / (net.median_ms * 1e-3);
  if (auto parsed = kernels::parse_isa(isa)) {
    bench::PeakLoop loop;
    if (bench::int8_peak_loop_for(*parsed, loop) && bench::peak_loop_available(loop))
      isa_peak = bench::measure_peak(loop, pool);
  }

  auto stage_json = [&](auto member) {
    return nlohmann::json{
        {"preprocess", member(pre)}, {"network", member(net)}, {"decode", member(dec)}, {"total", member(tot)}};
  };
  nlohmann::json j = {
      {"isa", isa},
      {"threads", args.threads},
      {"channels", arch.channels},
      {"input_channels", arch.input_channels},
      {"frames", args.frames},
      {"median_ms", stage_json([](const StageStats& s) { return s.median_ms; })},
      {"p99_ms", stage_json([](const StageStats& s) { return s.p99_ms; })},
      {"p999_ms", stage_json([](const StageStats& s) { return s.p999_ms; })},
      {"max_ms", stage_json([](const StageStats& s) { return s.max_ms; })},
      {"tail", tail_report(total_ms, frame_events, tot)},
      {"gmac_per_frame", gmacs},
      {"gmac_per_s", gmac_per_s},
      {"model_gmac_per_frame", model_gmacs},
      {"model_gmac_per_s", model_gmacs / (net.median_ms * 1e-3)},
      {"peak_gmac_per_s", machine_peak},
      {"peak_loop", machine_loop},
      {"isa_peak_gmac_per_s", isa_peak},
      {"pct_of_peak", machine_peak > 0 ? 100.0 * gmac_per_s / machine_peak : 0.0},
      {"network_process_cpu_ms", stats(net_cpu_ms).median_ms},
      {"loadavg_1min_before", load_before[0]},
      {"scheduling", scheduling},
      {"rate_hz", args.rate},
      {"budget_ms", kBudgetMs},
      {"within_budget", tot.median_ms <= kBudgetMs},
      {"network", description},
      {"model", source},
      {"cpu", kernels::describe_cpu_features()},
  };

  char pacing[64] = "frames back to back";
  if (args.rate > 0) std::snprintf(pacing, sizeof pacing, "frames paced at %g Hz", args.rate);
  std::printf("%s, %s; frame threads %s; %s\n", description.c_str(), source.c_str(), scheduling.c_str(), pacing);
  std::printf("%-11s %10s %10s %10s %10s\n", "stage", "median ms", "p99 ms", "p99.9 ms", "max ms");
  const std::pair<const char*, StageStats> rows[] = {
      {"preprocess", pre}, {"network", net}, {"decode", dec}, {"total", tot}};
  for (const auto& [name, s] : rows)
    std::printf("%-11s %10.3f %10.3f %10.3f %10.3f\n", name, s.median_ms, s.p99_ms, s.p999_ms, s.max_ms);
  const nlohmann::json& tail = j["tail"];
  std::printf(
      "tail: p99 = %.2f x median; frames at or above p99 with a page fault %.0f %% (all frames %.0f %%), "
      "preempted %.0f %% (%.0f %%), with a sleeping worker %.0f %% (%.0f %%)\n",
      tail["p99_over_median"].get<double>(), 100 * tail["share_with_page_faults"]["tail"].get<double>(),
      100 * tail["share_with_page_faults"]["all"].get<double>(), 100 * tail["share_preempted"]["tail"].get<double>(),
      100 * tail["share_preempted"]["all"].get<double>(), 100 * tail["share_with_sleeps"]["tail"].get<double>(),
      100 * tail["share_with_sleeps"]["all"].get<double>());
  std::printf(
      "network %.2f GMAC/frame executed (%.2f as specified): %.1f GMAC/s = %.1f %% of the %s peak (%.1f GMAC/s on %d "
      "thread%s); "
      "total %.2f ms vs the %.0f ms budget: %s\n",
      gmacs, model_gmacs, gmac_per_s, machine_peak > 0 ? 100.0 * gmac_per_s / machine_peak : 0.0, machine_loop.c_str(),
      machine_peak, args.threads, args.threads == 1 ? "" : "s", tot.median_ms, kBudgetMs,
      tot.median_ms <= kBudgetMs ? "within" : "OVER");
  if (load_before[0] > 0.5 * double(sysconf(_SC_NPROCESSORS_ONLN)))
    std::printf(
        "note: load average %.1f on %ld CPUs before the run: other work shared the cores (network CPU time "
        "%.2f ms per frame over %d thread%s)\n",
        load_before[0], sysconf(_SC_NPROCESSORS_ONLN), stats(net_cpu_ms).median_ms, args.threads,
        args.threads == 1 ? "" : "s");
  if (!args.json.empty()) {
    std::ofstream out(args.json);
    if (!out) throw Error("bench: cannot write " + args.json);
    out << j.dump(2) << "\n";
    if (!out) throw Error("bench: writing " + args.json + " failed");
  }
}

}  // namespace

void configure_bench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = &app;
  cmd->add_option("--model", args->model, "Model file (default: the bundled default model)");
  cmd->add_option("--channels", args->channels, "Time random int8 weights of channel size C instead of a model file")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--threads", args->threads, "Worker threads")->check(CLI::Range(1, 64));
  cmd->add_option("--isa", args->isa, "Kernel ISA for int8 models (auto, scalar, avx2, avxvnni, avx512vnni)");
  cmd->add_option("--frames", args->frames, "Timed frames (after --warmup untimed ones)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--warmup", args->warmup, "Untimed frames first (for at least 1 s when > 0)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--json", args->json, "Write the results as JSON");
  cmd->add_option("--realtime", args->realtime,
                  "Frame threads on SCHED_FIFO at this priority (1-99) and memory locked, as grconv-edge --realtime "
                  "(needs root or CAP_SYS_NICE; 0 = ordinary scheduling)")
      ->check(CLI::Range(0, 99));
  cmd->add_option("--rate", args->rate,
                  "Start timed frames at this rate in Hz, as a camera delivers them (0 = back to back). Real-time "
                  "threads that never sleep are throttled by Linux for 50 ms a second: pace them")
      ->check(CLI::Range(0.0, 10000.0));
  cmd->add_flag("--list-isas", args->list_isas,
                "Print the ISAs this build and this CPU can run, slowest first, one per line, and exit");
  cmd->callback([args] {
    if (args->list_isas) {
      for (kernels::Isa isa : kernels::available_isas()) std::printf("%s\n", kernels::isa_name(isa));
      return;
    }
    run_bench(*args);
  });
}

}  // namespace grconv::cli
