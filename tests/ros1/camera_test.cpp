// ros1: camera topics with a real roscore on 127.0.0.1: grconv-camera-replay --to ros1:NS (a camera driver's
// topics over TCPROS) → grconv-edge --source ros1:NS → grconv-echo over DDS. The grasps equal those of the
// same frames through the file source; a driver that dies makes the node wait and it recovers; the latency from
// the camera stamp to the GraspArray. And the md5s that make a ROS 1 driver's topics match ours.
#include <gtest/gtest.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/child_process.hpp"
#include "common/shared_data.hpp"
#include "common/stamp_latency.hpp"
#include "drivers/dds/domain_lease.hpp"
#include "ros1/ros_master.hpp"

namespace grconv::testing {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

std::string program(const std::string& name) { return std::string(GRCONV_BIN_DIR) + "/" + name; }
std::string source(const std::string& path) { return std::string(GRCONV_SOURCE_DIR) + "/" + path; }

TEST(Ros1SensorMsgs, Md5sumsAreThoseOfRos1Drivers) {
  EXPECT_STREQ(ros::message_traits::md5sum<sensor_msgs::Image>(), "060021388200f6f0f447d0fcd9c64743");
  EXPECT_STREQ(ros::message_traits::md5sum<sensor_msgs::CameraInfo>(), "c9a58c1b0b154e0e6da7578cb991d214");
  EXPECT_STREQ(ros::message_traits::datatype<sensor_msgs::Image>(), "sensor_msgs/Image");
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const json j = json::parse(line, nullptr, false);
    if (!j.is_discarded()) out.push_back(j);
  }
  return out;
}

template <class F>
bool eventually(F done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

class Ros1Camera : public RosMasterTest {
 protected:
  std::unique_ptr<dds::DomainLease> lease;
  const std::string model = source("models/default_int8.grcv");
  const std::string scenes = "cornell:" + source("scenes");

  void SetUp() override {
    ::setenv("CYCLONEDDS_URI", ("file://" + source("drivers/dds/loopback.xml")).c_str(), 1);
    lease = std::make_unique<dds::DomainLease>();
    for (const char* p : {"grconv-edge", "grconv-echo", "grconv-camera-replay"})
      ASSERT_TRUE(std::filesystem::exists(program(p))) << program(p) << " is not built";
    RosMasterTest::SetUp();
  }

  std::unique_ptr<ChildProcess> start(const std::string& name, std::vector<std::string> args) {
    args.insert(args.begin(), program(name));
    static int n = 0;
    const std::string base = dir / (name + std::to_string(n++));
    return std::make_unique<ChildProcess>(args, base + ".out", base + ".err");
  }
};

TEST_F(Ros1Camera, GraspsEqualTheFileSourceOnTheSameFrames) {
  auto ref_echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "4", "--timeout", "120"});
  std::this_thread::sleep_for(1s);
  auto ref_edge = start("grconv-edge", {"--source", scenes, "--model", model, "--rate", "1", "--once", "--crop",
                                        "centre", "--grasps", "3"});
  ASSERT_EQ(ref_edge->wait(120s), 0) << ref_edge->err();
  ASSERT_EQ(ref_echo->wait(30s), 0) << ref_echo->err() << ref_edge->err();
  std::map<std::string, json> reference;
  for (const json& a : json_lines(ref_echo->out())) reference[a["source_frame"]] = a;
  ASSERT_EQ(reference.size(), 4u);

  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "4", "--timeout", "120"});
  auto edge = start("grconv-edge", {"--source", "ros1:cam1", "--model", model, "--grasps", "3", "--frames", "4"});
  auto replay = start("grconv-camera-replay",
                      {"--to", "ros1:cam1", scenes, "--rate", "2", "--frames", "40", "--depth-encoding", "32FC1",
                       "--frame-id", "ros1_cam_optical", "--wait-for-subscriber", "30", "-v"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err() << replay->err();
  ASSERT_EQ(echo->wait(30s), 0) << echo->err() << edge->err();
  replay->signal(SIGTERM);
  ASSERT_EQ(replay->wait(10s), 0) << replay->err();
  const auto stamps = published_stamps(replay->err());
  const auto arrays = json_lines(echo->out());
  ASSERT_EQ(arrays.size(), 4u);
  for (const json& a : arrays) {
    EXPECT_EQ(a["header"]["frame_id"], "ros1_cam_optical");
    const auto it = stamps.find(header_stamp_ns(a["header"]));
    ASSERT_NE(it, stamps.end()) << "the GraspArray stamp is a published camera stamp: " << a["header"];
    ASSERT_TRUE(reference.count(it->second)) << it->second;
    const json& ref = reference.at(it->second);
    ASSERT_EQ(a["grasps"].size(), ref["grasps"].size()) << it->second;
    ASSERT_GT(a["grasps"].size(), 0u);
    for (size_t i = 0; i < a["grasps"].size(); ++i) {
      const json &g = a["grasps"][i], &r = ref["grasps"][i];
      EXPECT_EQ(g["u"].get<double>(), r["u"].get<double>()) << it->second << " grasp " << i;
      EXPECT_EQ(g["v"].get<double>(), r["v"].get<double>()) << it->second << " grasp " << i;
      EXPECT_NEAR(g["angle"].get<double>(), r["angle"].get<double>(), 1e-4) << it->second << " grasp " << i;
      EXPECT_NEAR(g["quality"].get<double>(), r["quality"].get<double>(), 1e-4) << it->second << " grasp " << i;
    }
  }
}

TEST_F(Ros1Camera, ReportsWaitingForSourceWhenTheDriverDiesAndRecovers) {
  auto status = start("grconv-echo", {"rt/grconv/status", "--timeout", "300"});
  auto edge = start("grconv-edge", {"--source", "ros1:cam2", "--model", model, "--status-period", "0.25"});
  const std::vector<std::string> replay_args = {
      "--to", "ros1:cam2", scenes, "--rate", "5", "--loop", "--wait-for-subscriber", "30"};
  auto state_after = [&](size_t from, const std::string& state, uint64_t min_captured) {
    const auto s = json_lines(status->out());
    for (size_t i = from; i < s.size(); ++i)
      if (s[i]["state"] == state && s[i]["frames_captured"].get<uint64_t>() >= min_captured) return true;
    return false;
  };
  ASSERT_TRUE(eventually([&] { return state_after(0, "waiting-for-source", 0); }, 30s)) << status->out();
  auto driver = start("grconv-camera-replay", replay_args);
  ASSERT_TRUE(eventually([&] { return state_after(0, "running", 3); }, 60s)) << edge->err() << driver->err();
  driver->signal(SIGKILL);
  driver->wait(10s);
  const size_t killed_at = json_lines(status->out()).size();
  ASSERT_TRUE(eventually([&] { return state_after(killed_at, "waiting-for-source", 3); }, 10s)) << status->out();
  const uint64_t captured = json_lines(status->out()).back()["frames_captured"];
  const size_t waiting_at = json_lines(status->out()).size();
  auto driver2 = start("grconv-camera-replay", replay_args);
  ASSERT_TRUE(eventually([&] { return state_after(waiting_at, "running", captured + 3); }, 60s))
      << edge->err() << driver2->err();
  driver2->signal(SIGTERM);
  edge->signal(SIGTERM);
  EXPECT_EQ(edge->wait(30s), 0) << edge->err();
  status->signal(SIGTERM);
  status->wait(10s);
}

// docs/edge.md quotes the numbers this prints (the Cornell samples, 640x480, 16UC1 depth, 10 Hz).
TEST_F(Ros1Camera, LatencyFromCameraStampToGraspArray) {
  auto echo = start("grconv-echo", {"rt/grconv/grasps", "--count", "60", "--timeout", "120", "--info"});
  auto edge = start("grconv-edge", {"--source", "ros1:latency_cam", "--model", model, "--frames", "60"});
  auto replay = start("grconv-camera-replay",
                      {"--to", "ros1:latency_cam", scenes, "--rate", "10", "--loop", "--wait-for-subscriber", "30"});
  ASSERT_EQ(edge->wait(120s), 0) << edge->err() << replay->err();
  echo->signal(SIGTERM);
  echo->wait(10s);
  replay->signal(SIGTERM);
  replay->wait(10s);
  const StampLatency latency = stamp_to_reception(json_lines(echo->out()));
  const std::vector<double>& ms = latency.sorted_ms;
  const double p50 = latency.p50, p99 = latency.p99;
  ASSERT_GE(ms.size(), 30u) << edge->err();
  std::printf("ros1 camera stamp -> GraspArray received: p50 %.1f ms, p99 %.1f ms over %zu frames\n", p50, p99,
              ms.size());
  RecordProperty("p50_ms", std::to_string(p50));
  RecordProperty("p99_ms", std::to_string(p99));
  EXPECT_GT(ms.front(), 0);
  EXPECT_LT(p50, 2000);
}

}  // namespace
}  // namespace grconv::testing
