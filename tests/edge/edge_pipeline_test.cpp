// The edge node's parts in one process: the newest-wins mailbox, latency percentiles, deprojection, the
// grasp pipeline against the stages called by hand, and the node publishing over DDS.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <chrono>
#include <cmath>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "drivers/camera/file_replay.hpp"
#include "drivers/dds/topics.hpp"
#include "grconv-edge/edge_node.hpp"
#include "grconv-edge/frame_mailbox.hpp"
#include "grconv-edge/grasp_pipeline.hpp"
#include "grconv-edge/latency_window.hpp"
#include "grconv-edge/prepared_handoff.hpp"
#include "edge_test_support.hpp"
#include "model/base/error.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

TEST(FrameMailbox, NewestFrameWinsAndDropsAreCounted) {
  edge::FrameMailbox box;
  for (uint64_t i = 0; i < 3; ++i) {
    box.back().sequence = i;
    box.publish();
  }
  camera::Frame* f = box.take();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->sequence, 2u);
  EXPECT_EQ(box.dropped(), 2u);
  EXPECT_EQ(box.published(), 3u);
  box.back().sequence = 3;
  box.publish();
  box.close(true);
  f = box.take();
  ASSERT_NE(f, nullptr) << "draining hands out the last frame";
  EXPECT_EQ(f->sequence, 3u);
  EXPECT_EQ(box.take(), nullptr);
}

TEST(FrameMailbox, ClosingWithoutDrainDiscardsThePendingFrame) {
  edge::FrameMailbox box;
  box.back().sequence = 1;
  box.publish();
  box.close(false);
  EXPECT_EQ(box.take(), nullptr);
}

TEST(FrameMailbox, ProducerNeverTouchesTheFrameBeingProcessed) {
  edge::FrameMailbox box;
  std::atomic<bool> bad{false};
  std::thread consumer([&] {
    while (camera::Frame* f = box.take()) {
      const uint64_t seen = f->sequence;
      std::this_thread::sleep_for(1ms);
      if (f->sequence != seen) bad = true;
    }
  });
  for (uint64_t i = 0; i < 2000; ++i) {
    box.back().sequence = i;
    box.publish();
  }
  box.close(true);
  consumer.join();
  EXPECT_FALSE(bad);
  EXPECT_GT(box.dropped(), 0u);
}

TEST(PreparedHandoff, NewestReadyFrameWinsAndTheOlderIsCounted) {
  edge::PreparedHandoff handoff;
  edge::PreparedFrame* a = handoff.acquire();
  edge::PreparedFrame* b = handoff.acquire();
  ASSERT_NE(a, b);
  a->frame.sequence = 1;
  b->frame.sequence = 2;
  handoff.submit(a);
  handoff.submit(b);  // the network never took frame 1
  edge::PreparedFrame* taken = handoff.take();
  EXPECT_EQ(taken->frame.sequence, 2u);
  EXPECT_EQ(handoff.dropped(), 1u);
  handoff.release(taken);
}

TEST(PreparedHandoff, FillerWaitsUntilTheNetworkReleasesASlot) {
  edge::PreparedHandoff handoff;
  edge::PreparedFrame* a = handoff.acquire();
  handoff.submit(a);
  edge::PreparedFrame* busy = handoff.take();  // the network works on it
  edge::PreparedFrame* b = handoff.acquire();  // the other slot: filled meanwhile
  handoff.submit(b);
  std::atomic<bool> got_third{false};
  std::thread filler([&] {
    edge::PreparedFrame* c = handoff.acquire();  // both in use: blocks
    got_third = c != nullptr;
    if (c) handoff.release(c);
  });
  std::this_thread::sleep_for(50ms);  // time for the filler to get a slot it must not get
  EXPECT_FALSE(got_third) << "a third frame would queue behind the network";
  EXPECT_EQ(handoff.take(), b) << "the ready frame is next";
  handoff.release(busy);  // the network finished the first frame: its slot is free again
  filler.join();
  EXPECT_TRUE(got_third);
  EXPECT_EQ(handoff.dropped(), 0u);
  handoff.release(b);
}

TEST(PreparedHandoff, ClosingWithoutDrainDiscardsReadyFramesAndWakesBothSides) {
  edge::PreparedHandoff handoff;
  edge::PreparedFrame* a = handoff.acquire();
  handoff.submit(a);
  edge::PreparedFrame* b = handoff.acquire();
  std::thread filler([&] { EXPECT_EQ(handoff.acquire(), nullptr); });
  std::this_thread::sleep_for(20ms);
  handoff.close(false);
  filler.join();
  EXPECT_EQ(handoff.take(), nullptr);
  handoff.release(b);
  // Draining: what is ready still goes out, then nothing.
  edge::PreparedHandoff draining;
  edge::PreparedFrame* c = draining.acquire();
  draining.submit(c);
  draining.close(true);
  EXPECT_EQ(draining.take(), c);
  draining.release(c);
  EXPECT_EQ(draining.take(), nullptr);
}

TEST(LatencyWindow, NearestRankPercentiles) {
  edge::LatencyWindow w(100);
  EXPECT_EQ(w.summary().frames, 0u);
  for (int i = 1; i <= 100; ++i) {
    msg::StageLatency l;
    l.total_ms = float(i);
    l.network_ms = float(101 - i);
    w.add(l);
  }
  const auto s = w.summary();
  EXPECT_EQ(s.frames, 100u);
  EXPECT_EQ(s.p50.total_ms, 50.f);
  EXPECT_EQ(s.p90.total_ms, 90.f);
  EXPECT_EQ(s.p99.total_ms, 99.f);
  EXPECT_EQ(s.max.total_ms, 100.f);
  EXPECT_EQ(s.p50.network_ms, 50.f);
  msg::StageLatency big;
  big.total_ms = 1000;
  w.add(big);  // replaces the oldest (1 ms)
  EXPECT_EQ(w.summary().max.total_ms, 1000.f);
  EXPECT_EQ(w.summary().frames, 100u);
}

calib::CameraIntrinsics simple_camera() {
  calib::CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 500;
  k.cx = 320;
  k.cy = 240;
  return k;
}

TEST(Deprojection, MedianDepthIgnoresHoles) {
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.0));
  depth.at<float>(100, 100) = 0;
  depth.at<float>(100, 101) = NAN;
  depth.at<float>(101, 100) = 5.0f;  // an outlier the median ignores
  std::vector<float> scratch;
  EXPECT_FLOAT_EQ(edge::depth_at(depth, 100, 100, 2, scratch), 1.0f);
  depth(cv::Rect(0, 0, 20, 20)).setTo(0);
  EXPECT_TRUE(std::isnan(edge::depth_at(depth, 5, 5, 2, scratch)));
  EXPECT_FLOAT_EQ(edge::depth_at(depth, -2, 478, 4, scratch), 1.0f) << "clipped at the image border";
  EXPECT_TRUE(std::isnan(edge::depth_at(depth, -30, 700, 4, scratch))) << "entirely outside";
}

TEST(Deprojection, GraspOnAPlaneFacingTheCamera) {
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(0.8));
  std::vector<float> scratch;
  for (double angle : {0.0, std::numbers::pi / 2, 0.3}) {
    msg::Grasp g;
    g.u = 370;
    g.v = 190;
    g.angle = float(angle);
    g.width_px = 100;
    edge::deproject_grasp(simple_camera(), depth, 2, g, scratch);
    EXPECT_TRUE(g.depth_valid);
    EXPECT_NEAR(g.x, 50 * 0.8 / 500, 1e-6);
    EXPECT_NEAR(g.y, -50 * 0.8 / 500, 1e-6);
    EXPECT_NEAR(g.z, 0.8, 1e-6);
    EXPECT_NEAR(g.width_m, 100 * 0.8 / 500, 1e-6) << "angle " << angle;
  }
  msg::Grasp hole;
  hole.u = 10;
  hole.v = 10;
  cv::Mat empty(480, 640, CV_32FC1, cv::Scalar(0));
  edge::deproject_grasp(simple_camera(), empty, 2, hole, scratch);
  EXPECT_FALSE(hole.depth_valid);
  EXPECT_TRUE(std::isnan(hole.z));
}

struct PipelineFixture : ::testing::Test {
  TempDir dir;
  std::string model = write_random_model(dir / "random_c2.grcv", 2, 11);
  std::unique_ptr<Network> network = load_network(model);
};

camera::Frame scene_frame(uint32_t seed) {
  camera::Frame f;
  make_scene(seed, f.image.rgb, f.image.depth);
  f.intrinsics = simple_camera();
  f.crop = centre_crop(480, 640);
  f.sequence = seed;
  f.capture_wall_ns = 1'000'000'000;
  f.capture_mono_ns = dds::monotonic_ns();
  f.name = "scene";
  return f;
}

TEST_F(PipelineFixture, SameGraspsAsTheStagesByHand) {
  edge::PipelineOptions o;
  o.decode.max_grasps = 5;
  edge::GraspPipeline pipeline(*network, o);
  const camera::Frame frame = scene_frame(1);
  msg::GraspArray out;
  pipeline.run(frame, out);

  Preprocessor pre;
  Tensor input;
  pre.run(frame.image, frame.crop, input);
  NetworkOutputs maps;
  network->run(input, maps);
  GraspDecoder decoder(o.decode);
  std::vector<Grasp> grasps;
  decoder.decode(maps, grasps);

  ASSERT_FALSE(grasps.empty()) << "the random model's Q bias should give peaks";
  ASSERT_EQ(out.grasps.size(), grasps.size());
  for (size_t i = 0; i < grasps.size(); ++i) {
    EXPECT_EQ(out.grasps[i].u, float(grasps[i].col + 208));
    EXPECT_EQ(out.grasps[i].v, float(grasps[i].row + 128));
    EXPECT_EQ(out.grasps[i].angle, grasps[i].angle);
    EXPECT_EQ(out.grasps[i].width_px, grasps[i].length);
    EXPECT_EQ(out.grasps[i].quality, grasps[i].quality);
  }
  EXPECT_EQ(out.frame_number, 1u);
  EXPECT_EQ(out.roi_x, 208);
  EXPECT_EQ(out.roi_width, 224);
  EXPECT_EQ(out.header.stamp.sec, 1);
  EXPECT_GT(out.latency.network_ms, 0.f);
  EXPECT_GE(out.latency.total_ms, out.latency.network_ms);

  // A second frame through the same pipeline gives the same answer for the same image.
  msg::GraspArray again;
  pipeline.run(frame, again);
  ASSERT_EQ(again.grasps.size(), out.grasps.size());
  EXPECT_EQ(again.grasps[0].u, out.grasps[0].u);
}

TEST_F(PipelineFixture, PrepareThenFinishGivesTheGraspsOfRun) {
  edge::PipelineOptions o;
  o.decode.max_grasps = 5;
  edge::GraspPipeline pipeline(*network, o);
  const camera::Frame frame = scene_frame(3);
  msg::GraspArray direct, split;
  pipeline.run(frame, direct);
  edge::PreparedFrame prepared;
  prepared.frame = frame;
  pipeline.prepare(prepared);
  pipeline.finish(prepared, split);
  ASSERT_FALSE(direct.grasps.empty());
  ASSERT_EQ(split.grasps.size(), direct.grasps.size());
  for (size_t i = 0; i < direct.grasps.size(); ++i) {
    EXPECT_EQ(split.grasps[i].u, direct.grasps[i].u);
    EXPECT_EQ(split.grasps[i].v, direct.grasps[i].v);
    EXPECT_EQ(split.grasps[i].angle, direct.grasps[i].angle);
    EXPECT_EQ(split.grasps[i].quality, direct.grasps[i].quality);
    EXPECT_EQ(split.grasps[i].z, direct.grasps[i].z);
  }
  EXPECT_EQ(split.frame_number, direct.frame_number);
  EXPECT_GT(split.latency.preprocess_ms, 0.f);
  EXPECT_GE(split.latency.total_ms, split.latency.preprocess_ms + split.latency.network_ms);
  camera::Frame no_depth = scene_frame(4);
  no_depth.image.depth.release();
  prepared.frame = no_depth;
  EXPECT_THROW(pipeline.prepare(prepared), Error);
}

TEST_F(PipelineFixture, FrameWithoutDepthIsRejectedForAnRgbdModel) {
  edge::GraspPipeline pipeline(*network, {});
  camera::Frame frame = scene_frame(2);
  frame.image.depth.release();
  msg::GraspArray out;
  EXPECT_THROW(pipeline.run(frame, out), Error);
}

struct EdgeNodeFixture : ::testing::Test {
  TempDir dir;
  std::string model = write_random_model(dir / "random_c2.grcv", 2, 5);
  void SetUp() override {
    dds_env();
    std::filesystem::create_directories(dir / "frames");
    for (int i = 0; i < 3; ++i) {
      cv::Mat rgb, depth;
      make_scene(uint32_t(40 + i), rgb, depth);
      const std::string stem = std::string(1, char('a' + i)) + "_frame";
      write_frame(dir / "frames", stem, rgb, depth);
    }
  }
  edge::EdgeOptions options(double rate) {
    edge::EdgeOptions o;
    o.source = "replay:" + (dir / "frames");
    o.source_options.rate_hz = rate;
    o.source_options.log = [](const std::string&) {};
    o.model_path = model;
    o.status_period_s = 0.2;
    return o;
  }
};

TEST_F(EdgeNodeFixture, PublishesEveryFrameAndAFinalStatus) {
  dds::Participant p;
  dds::Reader<msg::GraspArray> grasps(p, topics::kGrasps, topics::kGraspsQos);
  dds::Reader<msg::EdgeStatus> status(p, topics::kStatus, topics::kStatusQos);
  edge::EdgeNode node(options(4), p);
  node.start();
  std::vector<uint64_t> frames;
  msg::GraspArray g;
  msg::EdgeStatus last;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline && last.state != "finished") {
    while (grasps.try_take(g)) frames.push_back(g.frame_number);
    msg::EdgeStatus s;
    if (status.take(s, 50ms)) last = s;
  }
  while (grasps.try_take(g)) frames.push_back(g.frame_number);
  ASSERT_TRUE(node.wait_for(10s));
  EXPECT_EQ(last.state, "finished");
  EXPECT_EQ(last.frames_captured, 3u);
  // On a loaded machine inference may be slower than the camera: then newer frames replace older ones.
  EXPECT_EQ(last.frames_published + last.frames_dropped, 3u);
  EXPECT_EQ(frames.size(), last.frames_published) << "every published array arrived";
  EXPECT_TRUE(std::is_sorted(frames.begin(), frames.end()));
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back(), 2u) << "the last frame is always processed";
  EXPECT_EQ(last.frames_corrupt, 0u);
  EXPECT_EQ(last.model_hash, model_file_hash(model));
  EXPECT_EQ(last.window_frames, last.frames_published);
  EXPECT_GT(last.p50.total_ms, 0.f);
  EXPECT_GE(last.p99.total_ms, last.p50.total_ms);
  EXPECT_EQ(last.model, "float32 reference");
  EXPECT_TRUE(node.error().empty());
}

TEST_F(EdgeNodeFixture, CameraFasterThanInferenceDropsStaleFrames) {
  dds::Participant p;
  auto o = options(500);                                            // far faster than the network
  o.model_path = write_random_model(dir / "random_c8.grcv", 8, 6);  // slower than decoding a frame file
  o.source_options.max_frames = 30;
  edge::EdgeNode node(o, p);
  node.start();
  ASSERT_TRUE(node.wait_for(60s));
  const auto c = node.counters();
  EXPECT_EQ(c.captured, 30u);
  EXPECT_GT(c.dropped, 0u);
  EXPECT_EQ(c.published + c.failed + c.dropped, c.captured) << "every frame is processed or counted as dropped";
  // A frame waits at most for the frame in hand to finish: a queue would make waits grow frame after frame.
  const auto m = node.latency().max;
  const float slowest_frame = m.preprocess_ms + m.network_ms + m.decode_ms + m.deproject_ms;
  EXPECT_LT(m.queue_ms, 1.5f * slowest_frame + 200.f);
}

// Throughput mode changes when frames are preprocessed, not what is computed: the frames both modes publish
// carry the same grasps, and every captured frame is published, failed or counted as dropped.
TEST_F(EdgeNodeFixture, ThroughputModePublishesTheGraspsOfLatencyMode) {
  std::map<uint64_t, msg::GraspArray> by_mode[2];
  for (int mode = 0; mode < 2; ++mode) {
    dds::Participant p;
    dds::Reader<msg::GraspArray> grasps(p, topics::kGrasps, topics::kGraspsQos);
    auto o = options(4);
    o.throughput = mode == 1;
    edge::EdgeNode node(o, p);
    node.start();
    ASSERT_TRUE(node.wait_for(60s));
    msg::GraspArray g;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < deadline && !by_mode[mode].contains(2))
      if (grasps.take(g, 100ms)) by_mode[mode][g.frame_number] = g;
    const auto c = node.counters();
    EXPECT_EQ(c.captured, 3u);
    EXPECT_EQ(c.published + c.failed + c.dropped, c.captured) << "mode " << mode;
    ASSERT_TRUE(by_mode[mode].contains(2)) << "the last frame is always processed (mode " << mode << ")";
  }
  for (const auto& [frame, latency_first] : by_mode[0]) {
    if (!by_mode[1].contains(frame)) continue;  // dropped in one mode on a busy machine
    const msg::GraspArray& pipelined = by_mode[1][frame];
    ASSERT_EQ(pipelined.grasps.size(), latency_first.grasps.size()) << "frame " << frame;
    for (size_t i = 0; i < latency_first.grasps.size(); ++i) {
      EXPECT_EQ(pipelined.grasps[i].u, latency_first.grasps[i].u);
      EXPECT_EQ(pipelined.grasps[i].v, latency_first.grasps[i].v);
      EXPECT_EQ(pipelined.grasps[i].angle, latency_first.grasps[i].angle);
      EXPECT_EQ(pipelined.grasps[i].quality, latency_first.grasps[i].quality);
    }
  }
}

TEST_F(EdgeNodeFixture, ThroughputModeUnderAFastCameraCountsEveryFrame) {
  dds::Participant p;
  auto o = options(500);
  o.model_path = write_random_model(dir / "random_c8.grcv", 8, 6);
  o.source_options.max_frames = 30;
  o.throughput = true;
  edge::EdgeNode node(o, p);
  node.start();
  ASSERT_TRUE(node.wait_for(60s));
  const auto c = node.counters();
  EXPECT_EQ(c.captured, 30u);
  EXPECT_GT(c.dropped, 0u);
  EXPECT_EQ(c.published + c.failed + c.dropped, c.captured);
  EXPECT_GT(c.published, 0u);
  EXPECT_TRUE(node.error().empty()) << node.error();
}

// The threads of this process on SCHED_FIFO, by the kernel's account (field 41 of /proc/self/task/*/stat).
int fifo_threads() {
  int n = 0;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream in(task.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), {});
    const size_t name_end = stat.rfind(')');  // the thread name may contain spaces
    if (name_end == std::string::npos) continue;
    std::istringstream fields(stat.substr(name_end + 2));  // field 3 onwards
    std::string field;
    for (int i = 3; i <= 41 && fields >> field; ++i)
      if (i == 41 && field == "1") ++n;  // SCHED_FIFO
  }
  return n;
}

// --realtime: the network's pool worker (at load) and the frame worker (at start) run on SCHED_FIFO, capture
// and status do not, and frames flow as without it.
TEST_F(EdgeNodeFixture, RealtimePutsTheFrameThreadsOnSchedFifo) {
  bool permitted = false;  // tried on a throwaway thread
  std::thread probe([&] {
    sched_param sp{};
    sp.sched_priority = 1;
    permitted = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  });
  probe.join();
  if (!permitted) GTEST_SKIP() << "this process may not use SCHED_FIFO (not root, no CAP_SYS_NICE)";
  dds::Participant p;
  auto o = options(4);
  o.model_path.clear();  // the bundled int8 model: its executor has a pool
  o.network.threads = 2;
  o.realtime_priority = 5;
  ASSERT_EQ(fifo_threads(), 0);
  edge::EdgeNode node(o, p);
  EXPECT_EQ(fifo_threads(), 1) << "the pool's worker, set when the model is loaded";
  node.start();
  EXPECT_EQ(fifo_threads(), 2) << "and the frame worker; capture and status stay ordinary";
  ASSERT_TRUE(node.wait_for(60s));
  const auto c = node.counters();
  EXPECT_EQ(c.captured, 3u);
  EXPECT_EQ(c.published + c.dropped, 3u);
  EXPECT_EQ(c.failed, 0u);
  EXPECT_TRUE(node.error().empty()) << node.error();
}

TEST_F(EdgeNodeFixture, StopEndsAnEndlessSourceQuickly) {
  dds::Participant p;
  auto o = options(20);
  o.source_options.loop = true;
  edge::EdgeNode node(o, p);
  node.start();
  std::this_thread::sleep_for(300ms);  // the endless source under way
  const auto t0 = std::chrono::steady_clock::now();
  node.request_stop();
  ASSERT_TRUE(node.wait_for(10s));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_GT(node.counters().captured, 0u);
}

TEST_F(EdgeNodeFixture, BadSetUpIsAClearError) {
  dds::Participant p;
  auto o = options(5);
  o.model_path = dir / "missing.grcv";
  EXPECT_THROW(edge::EdgeNode(o, p), Error);
  o = options(5);
  o.source = "replay:" + (dir / "nothing-here");
  EXPECT_THROW(edge::EdgeNode(o, p), Error);
}

}  // namespace
}  // namespace grconv::testing
