#pragma once
// What the ROS 2 and the ROS 1 camera tests (tests/edge/ros2_camera_process_test.cpp, tests/ros1/camera_test.cpp)
// check the same way, whichever transport carries the camera driver's topics (grconv-camera-replay --to
// ros2:NS or ros1:NS, read by grconv-edge --source ros2:NS or ros1:NS).
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/dds_subscribers.hpp"
#include "common/eventually.hpp"
#include "common/json_lines.hpp"
#include "common/program_test.hpp"
#include "common/stamp_latency.hpp"

namespace grconv::testing {

// The grasps of GraspArray `a` equal those of `ref`, the same frame through a file source: the same pixel
// centres, angle and quality within 1e-4. `frame` names it in a failure.
inline void expect_same_grasps(const nlohmann::json& a, const nlohmann::json& ref, const std::string& frame) {
  ASSERT_EQ(a["grasps"].size(), ref["grasps"].size()) << frame;
  ASSERT_GT(a["grasps"].size(), 0u);
  for (size_t i = 0; i < a["grasps"].size(); ++i) {
    const nlohmann::json &g = a["grasps"][i], &r = ref["grasps"][i];
    EXPECT_EQ(g["u"].get<double>(), r["u"].get<double>()) << frame << " grasp " << i;
    EXPECT_EQ(g["v"].get<double>(), r["v"].get<double>()) << frame << " grasp " << i;
    EXPECT_NEAR(g["angle"].get<double>(), r["angle"].get<double>(), 1e-4) << frame << " grasp " << i;
    EXPECT_NEAR(g["quality"].get<double>(), r["quality"].get<double>(), 1e-4) << frame << " grasp " << i;
  }
}

// grconv-edge on camera topics `source` (ros2:NS or ros1:NS, with `model`) whose driver, grconv-camera-replay
// looping over `frames`, starts late, is killed and comes back: the status topic says waiting-for-source
// before the driver starts and after it dies, and running, with more frames captured, once it is back.
inline void expect_waiting_for_source_until_the_driver_returns(const TempDir& dir, const std::string& source,
                                                               const std::string& frames, const std::string& model) {
  using namespace std::chrono_literals;
  auto status = start_program(dir, "grconv-echo", {"rt/grconv/status", "--timeout", "300"});
  auto edge = start_program(dir, "grconv-edge", {"--source", source, "--model", model, "--status-period", "0.25"});
  const std::vector<std::string> replay_args = {
      "--to", source, frames, "--rate", "5", "--loop", "--wait-for-subscriber", "30"};
  auto state_after = [&](size_t from, const std::string& state, uint64_t min_captured) {
    const auto s = json_lines(status->out());
    for (size_t i = from; i < s.size(); ++i)
      if (s[i]["state"] == state && s[i]["frames_captured"].get<uint64_t>() >= min_captured) return true;
    return false;
  };
  ASSERT_TRUE(eventually([&] { return state_after(0, "waiting-for-source", 0); }, 30s)) << status->out();
  auto driver = start_program(dir, "grconv-camera-replay", replay_args);
  ASSERT_TRUE(eventually([&] { return state_after(0, "running", 3); }, 60s)) << edge->err() << driver->err();
  driver->signal(SIGKILL);
  driver->wait(10s);
  const size_t killed_at = json_lines(status->out()).size();
  ASSERT_TRUE(eventually([&] { return state_after(killed_at, "waiting-for-source", 3); }, 10s)) << status->out();
  const uint64_t captured = json_lines(status->out()).back()["frames_captured"];
  const size_t waiting_at = json_lines(status->out()).size();
  auto driver2 = start_program(dir, "grconv-camera-replay", replay_args);
  ASSERT_TRUE(eventually([&] { return state_after(waiting_at, "running", captured + 3); }, 60s))
      << edge->err() << driver2->err();
  driver2->signal(SIGTERM);
  edge->signal(SIGTERM);
  EXPECT_EQ(edge->wait(30s), 0) << edge->err();
  status->signal(SIGTERM);
  status->wait(10s);
}

// The bound on the camera stamp → GraspArray received latency (docs/edge.md, "Camera stamp → GraspArray
// received"): the controller's grasp_timeout_s. Grasps of a scene older than that are stale to the controller
// (it holds), so a node whose grasps come later half the time is of no use to it. Measured p50s on the loaded
// 2-vCPU machine are 10-45 ms: the bound fails on a fault (frames queueing, a stalled hop), not on load.
inline constexpr double kStampToGraspsP50BoundMs = 500;

// The camera stamp → GraspArray reception latency over 60 frames of `frames` at 10 Hz through camera topics
// `source`, with `model`. Prints "<transport> camera stamp -> GraspArray received: p50 …, p99 …" (docs/edge.md
// quotes it) and records p50_ms and p99_ms; at least 30 frames, the first positive, the p50 within
// kStampToGraspsP50BoundMs.
inline void measure_stamp_latency(const TempDir& dir, const std::string& transport, const std::string& source,
                                  const std::string& frames, const std::string& model) {
  using namespace std::chrono_literals;
  auto echo = start_program(dir, "grconv-echo", {"rt/grconv/grasps", "--count", "60", "--timeout", "120", "--info"});
  ASSERT_TRUE(wait_for_subscribers<msg::GraspArray>("rt/grconv/grasps", 1)) << echo->err();
  auto edge = start_program(dir, "grconv-edge", {"--source", source, "--model", model, "--frames", "60"});
  auto replay = start_program(dir, "grconv-camera-replay",
                              {"--to", source, frames, "--rate", "10", "--loop", "--wait-for-subscriber", "30"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err() << replay->err();
  echo->signal(SIGTERM);
  echo->wait(10s);
  replay->signal(SIGTERM);
  replay->wait(10s);
  const StampLatency latency = stamp_to_reception(json_lines(echo->out()));
  const std::vector<double>& ms = latency.sorted_ms;
  ASSERT_GE(ms.size(), 30u) << edge->err();
  std::printf("%s camera stamp -> GraspArray received: p50 %.1f ms, p99 %.1f ms over %zu frames\n", transport.c_str(),
              latency.p50, latency.p99, ms.size());
  ::testing::Test::RecordProperty("p50_ms", std::to_string(latency.p50));
  ::testing::Test::RecordProperty("p99_ms", std::to_string(latency.p99));
  EXPECT_GT(ms.front(), 0) << "the stamp is the camera's, before the grasps";
  EXPECT_LT(latency.p50, kStampToGraspsP50BoundMs) << "half the frames' grasps are stale to the controller";
}

// The stamps `grconv-camera-replay -v` published, in the order it published them.
inline std::vector<int64_t> published_stamps_in_order(const std::string& replay_stderr) {
  std::vector<int64_t> stamps;
  std::istringstream in(replay_stderr);
  std::string line;
  while (std::getline(in, line)) {
    char stem[256];
    long long ns = 0;
    if (std::sscanf(line.c_str(), "grconv-camera-replay: published %255s %lld", stem, &ns) == 2) stamps.push_back(ns);
  }
  return stamps;
}

// One bad camera message in a stream of good ones: grconv-edge on camera topics `source` (ros2:NS or ros1:NS,
// with `model` and `edge_args`) while grconv-camera-replay sends 14 frames of `frames` at `rate_hz` with `--bad bad`
// at frame 4 (for `bad_count` frames). The node stays up and keeps publishing EdgeStatus; the bad frame is a
// counted skip (frames_corrupt, or frames_dropped) whose reason, `reason`, is in an EdgeStatus message; at least
// half of the good frames after it come out as GraspArrays. With an empty `reason` the "bad" frames are good
// ones (REP 117 depth): nothing is skipped or fails.
inline void expect_rides_through_bad_frame(const TempDir& dir, const std::string& source, const std::string& frames,
                                           const std::string& model, const std::string& bad, const std::string& reason,
                                           int bad_count = 1, std::vector<std::string> edge_args = {},
                                           std::vector<std::string> replay_args = {}, double rate_hz = 5) {
  using namespace std::chrono_literals;
  constexpr int kFrames = 14, kBadAt = 4;
  auto status = start_program(dir, "grconv-echo", {"rt/grconv/status", "--timeout", "300"});
  auto grasps = start_program(dir, "grconv-echo", {"rt/grconv/grasps", "--timeout", "300"});
  std::vector<std::string> args = {"--source", source, "--model", model, "--status-period", "0.25", "--grasps", "3"};
  args.insert(args.end(), edge_args.begin(), edge_args.end());
  auto edge = start_program(dir, "grconv-edge", args);
  std::vector<std::string> replay = {"--to",
                                     source,
                                     frames,
                                     "--rate",
                                     std::to_string(rate_hz),
                                     "--frames",
                                     std::to_string(kFrames),
                                     "--bad",
                                     bad,
                                     "--bad-at",
                                     std::to_string(kBadAt),
                                     "--bad-count",
                                     std::to_string(bad_count),
                                     "--wait-for-subscriber",
                                     "30",
                                     "-v"};
  replay.insert(replay.end(), replay_args.begin(), replay_args.end());
  auto driver = start_program(dir, "grconv-camera-replay", replay);
  ASSERT_EQ(driver->wait(90s), 0) << driver->err() << edge->err();
  const std::vector<int64_t> stamps = published_stamps_in_order(driver->err());
  ASSERT_EQ(stamps.size(), size_t(kFrames)) << driver->err();
  // The good frames after the bad ones; with no reason, the "bad" frames are good ones too.
  const std::set<int64_t> good_after(stamps.begin() + kBadAt + (reason.empty() ? 0 : bad_count), stamps.end());
  const size_t needed = (good_after.size() + 1) / 2;
  auto arrays_after = [&] {
    size_t n = 0;
    for (const nlohmann::json& a : json_lines(grasps->out()))
      if (good_after.count(header_stamp_ns(a["header"]))) ++n;
    return n;
  };
  EXPECT_TRUE(eventually([&] { return arrays_after() >= needed; }, 20s))
      << arrays_after() << " of " << good_after.size() << " good frames after the bad one came out\n"
      << edge->err();
  // Still up, still reporting: a status sample from after the camera stopped.
  const size_t seen = json_lines(status->out()).size();
  ASSERT_TRUE(eventually([&] { return json_lines(status->out()).size() >= seen + 2; }, 10s)) << edge->err();
  ASSERT_TRUE(edge->running()) << edge->err();
  const auto samples = json_lines(status->out());
  const nlohmann::json& last = samples.back();
  if (reason.empty()) {
    // Nothing skipped but, at most, the first pair: camera_info travels on a connection of its own, so on a
    // loaded machine the first images can come before it (refused: "no camera_info received yet", as they must).
    EXPECT_EQ(last["frames_failed"], 0) << last;
    EXPECT_LE(last["frames_corrupt"].get<uint64_t>(), 1u) << last;
    for (const nlohmann::json& st : samples) {
      const std::string m = st["message"].get<std::string>();
      EXPECT_TRUE(m.empty() || m.find("no camera_info received yet") != std::string::npos) << st;
    }
  } else {
    EXPECT_GE(last["frames_corrupt"].get<uint64_t>() + last["frames_dropped"].get<uint64_t>(), uint64_t(bad_count))
        << last;
    bool said = false;
    for (const nlohmann::json& st : samples)
      said = said || st["message"].get<std::string>().find(reason) != std::string::npos;
    EXPECT_TRUE(said) << "no EdgeStatus message says '" << reason << "': " << last << "\n" << edge->err();
    EXPECT_NE(edge->err().find(reason), std::string::npos) << edge->err();
  }
  edge->signal(SIGTERM);
  EXPECT_EQ(edge->wait(30s), 0) << edge->err();
  for (auto* p : {&status, &grasps}) {
    (*p)->signal(SIGTERM);
    (*p)->wait(10s);
  }
}

}  // namespace grconv::testing
