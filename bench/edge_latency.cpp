// The edge node's latencies (for the README):
//   CameraFrameToPublish — a camera frame in memory → preprocess → network → decode → deproject → GraspArray
//     handed to DDS, as grconv-edge's worker does it (the bundled default model, or $GRCONV_EDGE_BENCH_MODEL,
//     else a random int8 GR-ConvNet3 C=16 with the reference checkpoint's shape: the cost does not depend on
//     the weights). Frames: the ../shared Cornell samples when present, else synthetic scenes.
//   DdsHop — one GraspArray (5 grasps) published → taken by a subscriber in another process over the loopback
//     configuration: one-way from the writer's source timestamp to the reader's take (same machine clock), and
//     the round trip through an echo process, halved.
//   EdgeNodeThroughput/0 and /1 — the whole node (capture, preprocess, network, publish threads) replaying the
//     sample scenes as fast as it can read them, latency-first (0) and in throughput mode (1, preprocess of
//     frame n + 1 beside the network on frame n): published frames per second (fps) and capture → publish
//     latency (p50_ms / p99_ms over the node's last 128 frames), on 2 inference threads.
//   CameraFrameToPublishVisuals/0 and /1 — CameraFrameToPublish as the worker does it with the visual thread off
//     (0) and on (1: grconv-edge's defaults, overlay and markers at 5 Hz each, a reader subscribed to both): the
//     frame thread's extra work is only the offer, so p50_ms / p99_ms of /1 stay within 5 % of /0;
//     worker_p50_ms / worker_p99_ms include the offer (the worker's time per frame before it takes the next).
// Each reports the median and p99 of its samples as counters (p50_ms / p99_ms, hop_p50_us / hop_p99_us).
#include <benchmark/benchmark.h>

#if !__has_include("grconv_grasps.h")  // configured with GRCONV_WITH_DDS=OFF: nothing to measure
#include <cstdio>
int main() {
  std::puts("bench_edge_latency: built without Cyclone DDS (GRCONV_WITH_DDS=OFF); nothing to measure");
  return 0;
}
#else

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivers/camera/file_replay.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/synthetic/synthetic_source.hpp"
#include "drivers/dds/domain_lease.hpp"
#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"
#include "grconv-edge/edge_node.hpp"
#include "grconv-edge/grasp_pipeline.hpp"
#include "grconv-edge/latency_window.hpp"
#include "grconv-edge/visual_publisher.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "model/runtime/quant/int8_network.hpp"
#include "model/runtime/network.hpp"
#include "model/base/paths.hpp"
#include "random_int8_model.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr const char* kPing = "rt/grconv/bench/ping";
constexpr const char* kPong = "rt/grconv/bench/pong";
constexpr grconv::dds::QosSpec kHopQos{grconv::dds::Reliability::reliable, grconv::dds::Durability::volatile_, 1};

std::unique_ptr<grconv::Network> bench_network(std::string& label) {
  std::string path;
  if (const char* env = std::getenv("GRCONV_EDGE_BENCH_MODEL"); env && *env) path = env;
  else if (fs::exists(grconv::default_model_path())) path = grconv::default_model_path();
  if (!path.empty()) {
    auto net = grconv::load_network(path);
    label = fs::path(path).filename().string() + " (" + net->description() + ")";
    return net;
  }
  auto net = std::make_unique<grconv::quant::Int8Network>(grconv::bench::random_int8_model(16),
                                                          grconv::NetworkOptions{});
  label = "random int8 C=16 (" + net->description() + ")";
  return net;
}

std::vector<grconv::camera::Frame> bench_frames() {
  grconv::camera::SourceOptions o;
  o.rate_hz = 0;
  o.log = [](const std::string&) {};
  const std::string cornell = std::string(GRCONV_SHARED_DIR) + "/data/cornell";
  std::unique_ptr<grconv::camera::FrameSource> source;
  o.max_frames = 8;
  if (fs::exists(cornell)) source = grconv::camera::open_source("cornell:" + cornell, o);
  else source = grconv::camera::make_synthetic_source(1, o);
  std::vector<grconv::camera::Frame> frames;
  grconv::camera::Frame f;
  while (source->next(f)) {
    frames.push_back(f);
    f = {};
  }
  return frames;
}

void set_percentiles(benchmark::State& state, std::vector<float>& samples, const char* p50, const char* p99) {
  state.counters[p50] = grconv::edge::percentile(samples, 50);
  state.counters[p99] = grconv::edge::percentile(samples, 99);
}

void BM_CameraFrameToPublish(benchmark::State& state) {
  grconv::dds::Participant participant;
  grconv::dds::Writer<grconv::msg::GraspArray> writer(participant, grconv::topics::kGrasps, grconv::topics::kGraspsQos);
  std::string label;
  std::unique_ptr<grconv::Network> network;
  try {
    network = bench_network(label);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  grconv::edge::PipelineOptions options;
  options.decode.max_grasps = 5;
  grconv::edge::GraspPipeline pipeline(*network, options);
  std::vector<grconv::camera::Frame> frames = bench_frames();
  if (frames.empty()) {
    state.SkipWithError("no frames");
    return;
  }
  grconv::msg::GraspArray out;
  std::vector<float> total_ms, network_ms;
  size_t i = 0;
  for (auto _ : state) {
    grconv::camera::Frame& frame = frames[i++ % frames.size()];
    frame.capture_mono_ns = grconv::dds::monotonic_ns();  // the camera hands the frame over now
    frame.capture_wall_ns = grconv::dds::wall_time_ns();
    pipeline.run(frame, out);
    writer.write(out);
    const int64_t done = grconv::dds::monotonic_ns();
    total_ms.push_back(float(double(done - frame.capture_mono_ns) * 1e-6));
    network_ms.push_back(out.latency.network_ms);
  }
  set_percentiles(state, total_ms, "p50_ms", "p99_ms");
  set_percentiles(state, network_ms, "network_p50_ms", "network_p99_ms");
  state.SetLabel(label);
}

void BM_CameraFrameToPublishVisuals(benchmark::State& state) {
  grconv::dds::Participant participant;
  grconv::dds::Writer<grconv::msg::GraspArray> writer(participant, grconv::topics::kGrasps, grconv::topics::kGraspsQos);
  // A viewer of both topics, so that the visual thread's samples really go out.
  grconv::dds::RawReader overlay_reader(participant, &sensor_msgs_msg_dds__Image__desc, grconv::topics::kOverlay,
                                        grconv::topics::kOverlayQos);
  grconv::dds::RawReader markers_reader(participant, &visualization_msgs_msg_dds__MarkerArray__desc,
                                        grconv::topics::kMarkers, grconv::topics::kMarkersQos);
  grconv::edge::VisualOptions vo;  // grconv-edge's defaults: 5 Hz each
  if (state.range(0) == 0) vo.overlay_rate_hz = vo.markers_rate_hz = 0;
  grconv::edge::VisualPublisher visuals(participant, vo);
  visuals.start();
  std::string label;
  std::unique_ptr<grconv::Network> network;
  try {
    network = bench_network(label);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  grconv::edge::PipelineOptions options;
  options.decode.max_grasps = 5;
  grconv::edge::GraspPipeline pipeline(*network, options);
  std::vector<grconv::camera::Frame> frames = bench_frames();
  if (frames.empty()) {
    state.SkipWithError("no frames");
    return;
  }
  grconv::msg::GraspArray out;
  std::vector<float> total_ms, busy_ms;
  size_t i = 0;
  for (auto _ : state) {
    grconv::camera::Frame& frame = frames[i++ % frames.size()];
    frame.capture_mono_ns = grconv::dds::monotonic_ns();
    frame.capture_wall_ns = grconv::dds::wall_time_ns();
    pipeline.run(frame, out);
    out.latency.total_ms = float(double(grconv::dds::monotonic_ns() - frame.capture_mono_ns) * 1e-6);
    writer.write(out);
    const int64_t done = grconv::dds::monotonic_ns();
    total_ms.push_back(float(double(done - frame.capture_mono_ns) * 1e-6));
    visuals.offer(frame, out);  // after the grasps went out, as the worker does it
    busy_ms.push_back(float(double(grconv::dds::monotonic_ns() - frame.capture_mono_ns) * 1e-6));
  }
  visuals.stop();
  set_percentiles(state, total_ms, "p50_ms", "p99_ms");
  set_percentiles(state, busy_ms, "worker_p50_ms", "worker_p99_ms");  // until the offer returned
  state.counters["overlays"] = double(visuals.overlays_published());
  state.counters["marker_arrays"] = double(visuals.markers_published());
  state.SetLabel(label + (state.range(0) ? ", overlay + markers at 5 Hz" : ", no visuals"));
}

pid_t spawn_echo_child() {
  char exe[4096] = {};
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return -1;
  char flag[] = "--dds-echo-child";
  char* argv[] = {exe, flag, nullptr};
  pid_t pid = -1;
  if (posix_spawn(&pid, exe, nullptr, nullptr, argv, environ) != 0) return -1;
  return pid;
}

// The other end of the hop: takes each ping and sends it back with the one-way latency it measured (µs) in
// latency.queue_ms, until a ping with frame_number UINT64_MAX.
int run_echo_child() {
  grconv::dds::Participant participant;
  grconv::dds::Reader<grconv::msg::GraspArray> ping(participant, kPing, kHopQos);
  grconv::dds::Writer<grconv::msg::GraspArray> pong(participant, kPong, kHopQos);
  grconv::msg::GraspArray m;
  grconv::dds::SampleInfo info;
  const auto give_up = std::chrono::steady_clock::now() + 600s;
  while (std::chrono::steady_clock::now() < give_up) {
    if (!ping.take(m, 1s, &info)) continue;
    if (m.frame_number == UINT64_MAX) return 0;
    m.latency.queue_ms = float(double(info.reception_ns - info.source_timestamp_ns) * 1e-3);
    pong.write(m);
  }
  return 1;
}

void BM_DdsHop(benchmark::State& state) {
  const pid_t child = spawn_echo_child();
  if (child <= 0) {
    state.SkipWithError("cannot start the echo process");
    return;
  }
  std::vector<float> one_way_us, half_rtt_us;
  {
    grconv::dds::Participant participant;
    grconv::dds::Writer<grconv::msg::GraspArray> ping(participant, kPing, kHopQos);
    grconv::dds::Reader<grconv::msg::GraspArray> pong(participant, kPong, kHopQos);
    if (!ping.wait_for_readers(1, 20000ms) || !pong.wait_for_writers(1, 20000ms)) {
      state.SkipWithError("the echo process was not discovered");
    } else {
      grconv::msg::GraspArray m;
      m.header.frame_id = "camera_color_optical_frame";
      m.camera_id = "camera";
      m.grasps.resize(5);
      grconv::msg::GraspArray back;
      uint64_t seq = 0;
      for (auto _ : state) {
        m.frame_number = seq++;
        const int64_t t0 = grconv::dds::monotonic_ns();
        ping.write(m);
        bool got = false;
        while (!got) {
          if (!pong.take(back, 2s)) {
            state.SkipWithError("pong lost");
            break;
          }
          got = back.frame_number == m.frame_number;
        }
        if (!got) break;
        const int64_t t1 = grconv::dds::monotonic_ns();
        half_rtt_us.push_back(float(double(t1 - t0) * 0.5e-3));
        one_way_us.push_back(back.latency.queue_ms);
      }
      m.frame_number = UINT64_MAX;
      ping.write(m);
      ping.wait_for_acks(1000ms);
    }
  }
  int status = 0;
  for (int i = 0; i < 200 && ::waitpid(child, &status, WNOHANG) == 0; ++i) std::this_thread::sleep_for(10ms);
  if (::waitpid(child, &status, WNOHANG) == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
  }
  set_percentiles(state, one_way_us, "hop_p50_us", "hop_p99_us");
  set_percentiles(state, half_rtt_us, "rtt_half_p50_us", "rtt_half_p99_us");
}

void BM_EdgeNodeThroughput(benchmark::State& state) {
  grconv::edge::EdgeOptions o;
  o.source = std::string("cornell:") + GRCONV_SOURCE_DIR + "/scenes";
  o.source_options.rate_hz = 1000;  // as fast as the frames can be read: the camera outpaces inference
  o.source_options.loop = true;
  o.source_options.log = [](const std::string&) {};
  if (const char* env = std::getenv("GRCONV_EDGE_BENCH_MODEL"); env && *env) o.model_path = env;
  o.network.threads = 2;
  o.pipeline.decode.max_grasps = 5;
  o.throughput = state.range(0) == 1;
  o.discovery_wait_s = 0;
  grconv::dds::Participant participant;
  for (auto _ : state) {
    grconv::edge::EdgeNode node(o, participant);
    node.start();
    std::this_thread::sleep_for(1s);  // warm-up
    const auto before = node.counters();
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(5s);
    const auto after = node.counters();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto latency = node.latency();
    node.request_stop();
    node.join();
    state.counters["fps"] = double(after.published - before.published) / s;
    state.counters["camera_fps"] = double(after.captured - before.captured) / s;
    state.counters["p50_ms"] = latency.p50.total_ms;
    state.counters["p99_ms"] = latency.p99.total_ms;
    state.counters["network_p50_ms"] = latency.p50.network_ms;
    state.SetLabel(std::string(o.throughput ? "throughput mode, " : "latency-first, ") + node.network_description());
  }
}

BENCHMARK(BM_EdgeNodeThroughput)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_CameraFrameToPublish)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
// Off, on, off, on: the same run, twice each, so that a drift of the machine shows as a spread.
BENCHMARK(BM_CameraFrameToPublishVisuals)
    ->Arg(0)
    ->Arg(1)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();
BENCHMARK(BM_DdsHop)->Unit(benchmark::kMicrosecond)->Iterations(2000)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // A domain of our own so a benchmark never meets a running demo or test (DDS stays on loopback: the
  // participant defaults to the bundled configuration).
  if (argc > 1 && std::strcmp(argv[1], "--dds-echo-child") == 0) return run_echo_child();
  grconv::dds::DomainLease domain;  // exported in GRCONV_DDS_DOMAIN, which the echo child inherits
  // One pass per benchmark: each already reports the median and p99 of its own samples.
  std::vector<char*> args(argv, argv + argc);
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
#endif  // grconv_grasps.h
