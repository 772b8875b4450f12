// The camera stalls, then delivers a corrupt frame, while grconv-edge runs (a replay source whose depth image
// is a FIFO: reading it blocks until this test writes into it). What must happen: the node keeps running and
// keeps publishing its status during the stall (captured/published counters frozen, nothing new published —
// no old grasps re-sent), counts the corrupt frame in the status topic when the camera comes back, and the
// next array it publishes is from a frame captured after the stall.
// (Corrupt frames in a replay folder without a stall: EdgeProcessOnModel.CorruptFramesAreSkippedAndCountedInStatus.)
// Run with the float and the int8 model: the int8 path of the node must behave the same.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <mutex>

#include "fault_support.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;

struct Received {
  double t;
  int64_t wall_ns;
  msg::GraspArray array;
};
struct StatusSeen {
  double t;
  msg::EdgeStatus status;
};

class CameraFaults : public ::testing::TestWithParam<ModelKind> {};
INSTANTIATE_TEST_SUITE_P(Models, CameraFaults, ::testing::Values(ModelKind::float32, ModelKind::int8), model_kind_name);

TEST_P(CameraFaults, StalledThenCorruptCameraKeepsTheNodeUpCountedAndNothingStalePublished) {
  dds_env();
  ASSERT_TRUE(std::filesystem::exists(program("grconv-edge")));
  TempDir dir;
  const std::string frames = dir / "frames";
  std::filesystem::create_directories(frames);
  const std::string model = write_test_model(dir.str(), GetParam());
  for (int i : {10, 11, 12, 13, 14, 15}) {
    cv::Mat rgb, depth;
    make_scene(300 + uint32_t(i), rgb, depth);
    write_frame(frames, "frame" + std::to_string(i) + "_", rgb, depth);
  }
  const std::string fifo = frames + "/frame11_d.tiff";  // frame 11's depth: the stalling camera
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);

  const dds::Participant participant;
  dds::Reader<msg::GraspArray> grasps(participant, topics::kGrasps, topics::kGraspsQos);
  dds::Reader<msg::EdgeStatus> statuses(participant, topics::kStatus, topics::kStatusQos);
  const auto t0 = Clock::now();
  std::mutex m;
  std::vector<Received> got;
  std::vector<StatusSeen> seen;
  std::atomic<bool> stop{false};
  std::thread listener([&] {
    msg::GraspArray a;
    msg::EdgeStatus s;
    while (!stop) {
      bool any = false;
      while (grasps.try_take(a)) {
        std::lock_guard lock(m);
        got.push_back({seconds_since(t0), dds::wall_time_ns(), a});
        any = true;
      }
      while (statuses.try_take(s)) {
        std::lock_guard lock(m);
        seen.push_back({seconds_since(t0), s});
        any = true;
      }
      if (!any) std::this_thread::sleep_for(1ms);
    }
  });
  auto snapshot = [&] {
    std::lock_guard lock(m);
    return std::make_pair(got, seen);
  };

  const double rate_hz = 10.0;
  Process edge({program("grconv-edge"), "--source", "replay:" + frames, "--model", model, "--rate", "10", "--once",
                "--status-period", "0.2"},
               dir / "edge.out", dir / "edge.err");
  // Frame 10 is published; then the camera blocks on frame 11.
  ASSERT_TRUE(eventually([&] { return !snapshot().first.empty(); }, 60s)) << edge.err();
  std::this_thread::sleep_for(300ms);  // frame 11 is due 100 ms later: the stall window starts once it blocks
  const double stall_from = seconds_since(t0);
  std::this_thread::sleep_for(2000ms);
  const double stall_to = seconds_since(t0);
  ASSERT_TRUE(edge.running()) << edge.err();
  {
    const auto [arrays, status] = snapshot();
    EXPECT_EQ(arrays.size(), 1u) << "nothing may be published while the camera delivers nothing";
    int during = 0;
    for (const StatusSeen& s : status)
      if (s.t > stall_from && s.t < stall_to) {
        ++during;
        EXPECT_EQ(s.status.state, "running");
        EXPECT_EQ(s.status.frames_captured, 1u);
        EXPECT_EQ(s.status.frames_published, 1u);
      }
    EXPECT_GE(during, 5) << "the status topic must go on during a stall (0.2 s period)";
  }
  // The camera comes back with garbage for frame 11, then frames 12-15 are fine.
  const int64_t unstalled_ns = dds::wall_time_ns();
  {
    const int fd = ::open(fifo.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    // No image signature: OpenCV opens the file once, finds no decoder and returns nothing (a TIFF signature
    // would make it open the FIFO a second time and block for good).
    const char junk[] = "definitely not an image";
    ASSERT_GT(::write(fd, junk, sizeof junk), 0);
    ::close(fd);
  }
  ASSERT_EQ(edge.wait(60s), 0) << edge.err();
  // The node's last words: the final status (sent three times, best effort).
  EXPECT_TRUE(eventually(
      [&] {
        const auto seen_now = snapshot().second;
        return !seen_now.empty() && seen_now.back().status.state == "finished";
      },
      10s));
  stop = true;
  listener.join();
  const auto [arrays, status] = snapshot();
  ASSERT_GE(arrays.size(), 2u) << edge.err();
  EXPECT_EQ(arrays[0].array.frame_number, 0u);
  for (size_t i = 1; i < arrays.size(); ++i) {
    EXPECT_GE(arrays[i].array.frame_number, 2u) << "frame 1 was corrupt";
    EXPECT_NE(arrays[i].array.source_frame, "frame11_");
    EXPECT_GT(arrays[i].array.header.stamp.to_ns(), unstalled_ns) << "published a frame captured before the stall";
    EXPECT_GT(arrays[i].array.header.stamp.to_ns(), arrays[i - 1].array.header.stamp.to_ns());
  }
  for (const Received& r : arrays) {
    // Capture → here minus the node's own processing: the delivery delay (loopback DDS; slack for a loaded CI).
    const double age_s = double(r.wall_ns - r.array.header.stamp.to_ns()) * 1e-9;
    const double latency_s = double(r.array.latency.total_ms) * 1e-3;
    EXPECT_LT(age_s - latency_s, 1.0 / rate_hz + 0.4) << "an array delivered long after it was computed";
  }
  ASSERT_FALSE(status.empty());
  bool counted_live = false;
  for (const StatusSeen& s : status) counted_live |= s.status.state == "running" && s.status.frames_corrupt == 1;
  EXPECT_TRUE(counted_live) << "the corrupt frame must show in the live status, not only the final one";
  EXPECT_EQ(status.back().status.frames_corrupt, 1u);
  EXPECT_NE(edge.err().find("frame11_d.tiff"), std::string::npos) << edge.err();
}

}  // namespace
}  // namespace grconv::testing
