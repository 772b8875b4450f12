// The end-to-end tests' grasp source, run as a separate process: the test binary re-executes itself with
// GRCONV_TEST_GRASP_PUBLISHER=<grasps.json> and this file's static initialiser, before gtest's main,
// turns that process into a publisher of the given GraspArray on rt/grconv/grasps at the given rate
// (fresh stamp and frame number each time) until it is killed. The grasps in the file were computed by
// the test from a rendered frame; the file also names the camera id ("camera_id", default "synthetic"). Stamps
// come from this process's clock: a test may run it under libfaketime to put that clock ahead.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "drivers/dds/messages.hpp"
#include "drivers/dds/topics.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

int publish_grasps(const char* path) {
  try {
    std::signal(SIGTERM, [](int) { g_stop = 1; });
    std::ifstream in(path);
    const nlohmann::json j = nlohmann::json::parse(in);
    grconv::msg::GraspArray m;
    m.header.frame_id = "camera_color_optical_frame";
    m.camera_id = j.value("camera_id", "synthetic");
    m.source_frame = j.value("source_frame", "");
    m.image_width = j.value("image_width", 640u);
    m.image_height = j.value("image_height", 480u);
    for (const auto& g : j.at("grasps")) {
      grconv::msg::Grasp out;
      out.u = g.at("u").get<float>();
      out.v = g.at("v").get<float>();
      out.angle = g.at("angle").get<float>();
      out.width_px = g.at("width_px").get<float>();
      out.jaw_px = out.width_px / 2;
      out.quality = g.at("quality").get<float>();
      out.x = g.at("x").get<float>();
      out.y = g.at("y").get<float>();
      out.z = g.at("z").get<float>();
      out.width_m = g.at("width_m").get<float>();
      out.depth_valid = true;
      m.grasps.push_back(out);
    }
    const double rate = j.value("rate_hz", 30.0);
    const grconv::dds::Participant participant;
    grconv::dds::Writer<grconv::msg::GraspArray> writer(participant, grconv::topics::kGrasps,
                                                        grconv::topics::kGraspsQos);
    auto next = std::chrono::steady_clock::now();
    while (!g_stop) {
      const int64_t now = grconv::dds::wall_time_ns();
      m.header.stamp = grconv::msg::Time::from_ns(now);
      writer.write(m, now);
      ++m.frame_number;
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(1.0 / rate));
      std::this_thread::sleep_until(next);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grasp publisher: %s\n", e.what());
    return 1;
  }
}

[[maybe_unused]] const int kRole = [] {
  const char* path = std::getenv("GRCONV_TEST_GRASP_PUBLISHER");
  if (path && *path) std::exit(publish_grasps(path));
  return 0;
}();

}  // namespace
