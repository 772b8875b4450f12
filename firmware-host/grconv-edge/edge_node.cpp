#include "grconv-edge/edge_node.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "common/camera_sources.hpp"
#include "drivers/dds/topics.hpp"
#include "kernels/cpu/cpu_features.hpp"
#include "kernels/threading/realtime.hpp"
#include "kernels/threading/thread_pool.hpp"
#include "model/base/error.hpp"
#include "model/runtime/decode/trained_width_scale.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/base/paths.hpp"

namespace grconv::edge {
namespace {

std::string resolve_model(const std::string& path) { return path.empty() ? default_model_path() : path; }

double seconds_since(int64_t t0_ns) { return double(dds::monotonic_ns() - t0_ns) * 1e-9; }

}  // namespace

EdgeNode::EdgeNode(const EdgeOptions& options, const dds::Participant& participant)
    : options_(options),
      model_path_(resolve_model(options.model_path)),
      grasps_writer_(participant, options.grasps_topic.empty() ? topics::kGrasps : options.grasps_topic,
                     topics::kGraspsQos),
      status_writer_(participant, options.status_topic.empty() ? topics::kStatus : options.status_topic,
                     topics::kStatusQos) {
  if (!(options_.status_period_s > 0)) throw Error("status period must be positive");
  if (!(options_.discovery_wait_s >= 0)) throw Error("discovery wait must not be negative");
  network_ = load_network(model_path_, options_.network);
  model_hash_ = model_file_hash(model_path_);
  const std::string description = network_->description();
  if (description.starts_with("int8")) {
    try {
      isa_ = kernels::isa_name(kernels::resolve_isa(options_.network.isa));
    } catch (const std::invalid_argument& e) {
      throw Error(std::string("--isa: ") + e.what());
    }
  } else {
    isa_ = "none (float32 reference)";
  }
  options_.pipeline.decode = decode_options_for_model(options_.pipeline.decode, model_path_);
  pipeline_ = std::make_unique<GraspPipeline>(*network_, options_.pipeline);
  add_linked_camera_sources();
  source_ = camera::open_source(options_.source, options_.source_options);
  visuals_ = std::make_unique<VisualPublisher>(participant, options_.visuals);
  if (options_.realtime_priority > 0) {
    // Here rather than in start(), so that a refusal stops the node before any thread runs.
    try {
      kernels::lock_memory();
      if (kernels::ThreadPool* pool = network_->thread_pool())
        kernels::make_pool_realtime(*pool, options_.realtime_priority);
    } catch (const std::runtime_error& e) {
      throw Error(std::string("--realtime: ") + e.what());
    }
  }
  if (!source_->has_depth() && pipeline_->input_mode() != InputMode::rgb)
    throw Error(source_->describe() + " delivers colour only, but the model takes " +
                to_string(pipeline_->input_mode()) + " input: use an RGB-only model");
}

EdgeNode::~EdgeNode() {
  request_stop();
  join();
}

void EdgeNode::start() {
  settle_discovery();
  start_mono_ns_ = dds::monotonic_ns();
  visuals_->start();
  capture_thread_ = std::thread([this] { capture_loop(); });
  if (options_.throughput) {
    prepare_thread_ = std::thread([this] { prepare_loop(); });
    worker_thread_ = std::thread([this] { pipelined_loop(); });
  } else {
    worker_thread_ = std::thread([this] { worker_loop(); });
  }
  status_thread_ = std::thread([this] { status_loop(); });
  if (options_.realtime_priority > 0) {
    // The threads a frame passes through (the pool's workers were set at construction); capture and status
    // stay ordinary. The same permission was granted a moment ago, so a refusal here is unexpected: stop.
    try {
      kernels::make_thread_realtime(worker_thread_.native_handle(), options_.realtime_priority);
      if (prepare_thread_.joinable())
        kernels::make_thread_realtime(prepare_thread_.native_handle(), options_.realtime_priority);
    } catch (const std::runtime_error& e) {
      request_stop();
      join();
      throw Error(std::string("--realtime: ") + e.what());
    }
  }
}

// Subscribers started before the node must not miss its first grasps, but a sample written before a reader
// has matched never reaches it, and discovery takes tens of milliseconds on loopback (more on a busy machine).
// So the node starts once the matched readers have been stable for 200 ms, or after discovery_wait_s.
void EdgeNode::settle_discovery() {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration<double>(options_.discovery_wait_s);
  uint32_t matched = grasps_writer_.matched_readers();
  auto stable_since = clock::now();
  while (clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const uint32_t now_matched = grasps_writer_.matched_readers();
    if (now_matched != matched) {
      matched = now_matched;
      stable_since = clock::now();
    } else if (matched > 0 && clock::now() - stable_since >= std::chrono::milliseconds(200)) {
      return;
    }
  }
}

void EdgeNode::request_stop() {
  stop_requested_ = true;
  if (source_) source_->stop();
  mailbox_.close(false);  // a pending frame is not worth finishing on shutdown
  handoff_.close(false);
}

void EdgeNode::fail(const std::string& why) {
  {
    std::lock_guard lock(mutex_);
    if (error_.empty()) error_ = why;
  }
  std::fprintf(stderr, "grconv-edge: error: %s\n", why.c_str());
}

void EdgeNode::capture_loop() {
  try {
    for (;;) {
      camera::Frame& frame = mailbox_.back();
      if (!source_->next(frame)) break;
      mailbox_.publish();
    }
  } catch (const std::exception& e) {
    fail("source " + options_.source + ": " + e.what());
  }
  mailbox_.close(!stop_requested_);  // the source ended by itself: the last frame still gets processed
  std::lock_guard lock(mutex_);
  capture_done_ = true;
}

void EdgeNode::count_failure(const camera::Frame& frame, const Error& e) {
  failed_.fetch_add(1);
  const std::string line = "frame " + std::to_string(frame.sequence) + " (" + frame.name + ") failed: " + e.what();
  // Not a log line per frame at camera rate: the first, then at most one every 5 s with how many there were.
  const int64_t now = dds::monotonic_ns();
  uint64_t held_back = 0;
  bool log = false;
  {
    std::lock_guard lock(mutex_);
    last_message_ = line;
    if (last_failure_log_ns_ == 0 || now - last_failure_log_ns_ >= 5'000'000'000) {
      log = true;
      last_failure_log_ns_ = now;
      held_back = failures_unlogged_;
      failures_unlogged_ = 0;
    } else {
      ++failures_unlogged_;
    }
  }
  if (log)
    std::fprintf(stderr, "grconv-edge: warning: %s%s\n", line.c_str(),
                 held_back ? (" (and " + std::to_string(held_back) + " more failed frames since the last line)").c_str()
                           : "");
}

bool EdgeNode::publish_grasps(const camera::Frame& frame) {
  try {
    grasps_msg_.latency.total_ms = float(double(dds::monotonic_ns() - frame.capture_mono_ns) * 1e-6);
    grasps_writer_.write(grasps_msg_);
  } catch (const Error& e) {
    fail(e.what());
    return false;
  }
  latency_.add(grasps_msg_.latency);
  published_.fetch_add(1);
  return true;
}

void EdgeNode::worker_loop() {
  while (camera::Frame* frame = mailbox_.take()) {
    try {
      pipeline_->run(*frame, grasps_msg_);
    } catch (const Error& e) {
      count_failure(*frame, e);
      continue;
    }
    if (!publish_grasps(*frame)) break;
    visuals_->offer(*frame, grasps_msg_);
  }
  worker_finished();
}

void EdgeNode::prepare_loop() {
  while (PreparedFrame* slot = handoff_.acquire()) {
    camera::Frame* frame = mailbox_.take();  // the newest frame, taken once a slot is free
    if (!frame) {
      handoff_.release(slot);
      break;
    }
    std::swap(slot->frame, *frame);  // buffers trade places: nothing is copied or allocated
    try {
      pipeline_->prepare(*slot);
    } catch (const Error& e) {
      count_failure(slot->frame, e);
      handoff_.release(slot);
      continue;
    }
    handoff_.submit(slot);
  }
  handoff_.close(!stop_requested_);  // the source ended by itself: what is prepared still gets published
}

void EdgeNode::pipelined_loop() {
  while (PreparedFrame* prepared = handoff_.take()) {
    bool published = true;
    try {
      pipeline_->finish(*prepared, grasps_msg_);
      published = publish_grasps(prepared->frame);
      if (published) visuals_->offer(prepared->frame, grasps_msg_);
    } catch (const Error& e) {
      count_failure(prepared->frame, e);
    }
    handoff_.release(prepared);
    if (!published) break;
  }
  worker_finished();
}

void EdgeNode::worker_finished() {
  // A failed writer leaves the capture (and preprocess) threads running: stop them too.
  if (!error().empty()) request_stop();
  {
    std::lock_guard lock(mutex_);
    worker_done_ = true;
  }
  cv_.notify_all();
}

EdgeCounters EdgeNode::counters() const {
  EdgeCounters c;
  c.captured = source_->delivered();
  c.published = published_.load();
  c.dropped = mailbox_.dropped() + handoff_.dropped() + source_->dropped();
  c.corrupt = source_->corrupt();
  c.failed = failed_.load();
  return c;
}

std::string EdgeNode::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void EdgeNode::publish_status(const char* state, double elapsed_s) {
  const EdgeCounters c = counters();
  const LatencyWindow::Summary s = latency_.summary();
  const double dt = elapsed_s - last_status_s_;
  msg::EdgeStatus& m = status_msg_;
  m.header.stamp = msg::Time::from_ns(dds::wall_time_ns());
  m.header.frame_id = options_.pipeline.frame_id;
  m.camera_id = options_.pipeline.camera_id;
  m.source = options_.source;
  m.state = state;
  {
    std::lock_guard lock(mutex_);
    m.message = !error_.empty() ? error_ : last_message_;
  }
  if (m.message.empty()) m.message = source_->last_problem();
  // Free text: cut to the IDL's bound rather than refuse the status sample (the writer refuses longer strings).
  if (m.message.size() > msg::kMaxStatusMessage) {
    m.message.resize(msg::kMaxStatusMessage - 3);
    m.message += "...";
  }
  std::replace(m.message.begin(), m.message.end(), '\0', ' ');
  m.model_hash = model_hash_;
  m.model = network_->description();
  m.isa = isa_;
  m.threads = uint32_t(options_.network.threads);
  m.camera_rate_hz = dt > 0 ? float(double(c.captured - last_captured_) / dt) : 0.f;
  m.publish_rate_hz = dt > 0 ? float(double(c.published - last_published_) / dt) : 0.f;
  m.frames_captured = c.captured;
  m.frames_published = c.published;
  m.frames_dropped = c.dropped;
  m.frames_corrupt = c.corrupt;
  m.frames_failed = c.failed;
  m.window_frames = uint32_t(s.frames);
  m.p50 = s.p50;
  m.p90 = s.p90;
  m.p99 = s.p99;
  m.max = s.max;
  m.uptime_s = elapsed_s;
  status_writer_.write(m);
  last_captured_ = c.captured;
  last_published_ = c.published;
  last_status_s_ = elapsed_s;
  if (options_.verbose)
    std::fprintf(stderr,
                 "grconv-edge: %s: %.1f Hz in, %.1f Hz out; total latency p50 %.1f ms p99 %.1f ms (network p50 %.1f "
                 "ms); %llu captured, %llu published, %llu dropped, %llu corrupt, %llu failed\n",
                 state, double(m.camera_rate_hz), double(m.publish_rate_hz), double(s.p50.total_ms),
                 double(s.p99.total_ms), double(s.p50.network_ms), (unsigned long long)c.captured,
                 (unsigned long long)c.published, (unsigned long long)c.dropped, (unsigned long long)c.corrupt,
                 (unsigned long long)c.failed);
}

void EdgeNode::status_loop() {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.status_period_s));
  auto next = std::chrono::steady_clock::now() + period;
  try {
    for (;;) {
      {
        std::unique_lock lock(mutex_);
        if (cv_.wait_until(lock, next, [this] { return worker_done_; })) break;
      }
      publish_status(source_->waiting() ? "waiting-for-source" : "running", seconds_since(start_mono_ns_));
      next += period;
    }
    // Let matched subscribers acknowledge the last grasps before the writer goes away with the process.
    grasps_writer_.wait_for_acks(std::chrono::milliseconds(1000));
    // The final status says why the node stopped. The status topic is best effort and the process exits right
    // after, so the same snapshot goes out three times, 50 ms apart: a reader that misses one still learns it.
    for (int i = 0; i < 3; ++i) {
      if (i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      publish_status(error().empty() ? "finished" : "error", seconds_since(start_mono_ns_));
    }
  } catch (const std::exception& e) {
    fail(std::string("status: ") + e.what());
  }
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  cv_.notify_all();
}

bool EdgeNode::wait_for(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return finished_; });
}

void EdgeNode::join() {
  for (std::thread* t : {&capture_thread_, &prepare_thread_, &worker_thread_, &status_thread_})
    if (t->joinable()) t->join();
  if (visuals_) visuals_->stop();  // after the worker: no offer can come any more
}

}  // namespace grconv::edge
