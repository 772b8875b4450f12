#pragma once
// The edge node: a capture thread pulls frames from the source into a newest-wins mailbox, a worker runs
// each frame through the grasp pipeline and publishes the GraspArray, and a status thread publishes
// EdgeStatus every period (and once more at the end). Inference slower than the camera drops frames (counted)
// instead of queueing them. Throughput mode (EdgeOptions::throughput) adds a preprocess thread between the
// mailbox and the worker, so frame n + 1 is preprocessed while the network runs frame n: more frames per second
// when the camera outpaces inference, at up to one network time more latency. The default is latency-first.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "drivers/camera/frame_source.hpp"
#include "drivers/dds/messages.hpp"
#include "grconv-edge/frame_mailbox.hpp"
#include "grconv-edge/grasp_pipeline.hpp"
#include "grconv-edge/latency_window.hpp"
#include "grconv-edge/prepared_handoff.hpp"
#include "grconv-edge/visual_publisher.hpp"
#include "model/base/error.hpp"
#include "model/runtime/network.hpp"

namespace grconv::edge {

struct EdgeOptions {
  std::string source;  // camera::open_source spec, e.g. "cornell:DIR"
  camera::SourceOptions source_options;
  std::string model_path;  // empty: the bundled default model
  NetworkOptions network;
  PipelineOptions pipeline;
  double status_period_s = 1.0;
  double discovery_wait_s = 1.0;           // at start, at most this long for already running subscribers to match
  std::string grasps_topic, status_topic;  // empty: topics::kGrasps / kStatus
  bool verbose = false;                    // a status line on stderr every period
  bool throughput = false;                 // preprocess frame n + 1 while the network runs frame n
  int realtime_priority = 0;               // > 0: the frame threads on SCHED_FIFO at it, memory locked

  // The overlay image and the RViz markers: off here (rates 0); grconv-edge turns them on at 5 Hz.
  VisualOptions visuals{0, 0, {}, {}, {}, {}};
};

struct EdgeCounters {
  uint64_t captured = 0, published = 0, dropped = 0, corrupt = 0, failed = 0;
};

class EdgeNode {
 public:
  // Loads the model, opens the source and creates the writers; throws grconv::Error naming the problem.
  EdgeNode(const EdgeOptions& options, const dds::Participant& participant);
  ~EdgeNode();  // stops and joins
  EdgeNode(const EdgeNode&) = delete;
  EdgeNode& operator=(const EdgeNode&) = delete;

  void start();
  // Thread-safe and async-friendly: ends capture; the worker finishes its current frame and stops.
  void request_stop();
  // Waits up to `timeout` for the node to finish (source ended, stopped, or failed); true when finished.
  bool wait_for(std::chrono::milliseconds timeout);
  void join();

  EdgeCounters counters() const;
  std::string error() const;  // why it stopped with an error ("" otherwise)
  const std::string& model_hash() const { return model_hash_; }
  std::string network_description() const { return network_->description(); }
  LatencyWindow::Summary latency() const { return latency_.summary(); }
  const VisualPublisher& visuals() const { return *visuals_; }

 private:
  void capture_loop();
  void worker_loop();
  void prepare_loop();    // throughput mode: mailbox → preprocess → handoff
  void pipelined_loop();  // throughput mode's worker: handoff → network → publish
  void count_failure(const camera::Frame& frame, const Error& e);
  bool publish_grasps(const camera::Frame& frame);  // false when the writer failed (the node then stops)
  void worker_finished();
  void status_loop();
  void settle_discovery();
  void publish_status(const char* state, double elapsed_s);
  void fail(const std::string& why);

  EdgeOptions options_;
  std::string model_path_, model_hash_, isa_;
  std::unique_ptr<Network> network_;
  std::unique_ptr<camera::FrameSource> source_;
  std::unique_ptr<GraspPipeline> pipeline_;
  std::unique_ptr<VisualPublisher> visuals_;  // after the pipeline: the frame thread offers it each frame
  dds::Writer<msg::GraspArray> grasps_writer_;
  dds::Writer<msg::EdgeStatus> status_writer_;
  FrameMailbox mailbox_;
  PreparedHandoff handoff_;
  LatencyWindow latency_;
  msg::GraspArray grasps_msg_;
  msg::EdgeStatus status_msg_;

  std::atomic<uint64_t> published_{0}, failed_{0};
  std::atomic<bool> stop_requested_{false};
  int64_t start_mono_ns_ = 0;
  uint64_t last_captured_ = 0, last_published_ = 0;
  double last_status_s_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool capture_done_ = false, worker_done_ = false, finished_ = false;
  std::string error_, last_message_;
  int64_t last_failure_log_ns_ = 0;  // count_failure's log throttle
  uint64_t failures_unlogged_ = 0;
  std::thread capture_thread_, prepare_thread_, worker_thread_, status_thread_;
};

}  // namespace grconv::edge
