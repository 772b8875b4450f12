// grconv-camera-replay --to ros2:NAMESPACE|ros1:NAMESPACE DIR: publishes a folder of frame pairs (Cornell, Jacquard,
// `grconv synth` or replay folders) as a ROS 2 camera driver does: sensor_msgs/Image colour (rgb8, or bgr8 / rgba8) on
// <ns>/color/image_raw, depth aligned to colour (16UC1 millimetres or 32FC1 metres) on
// <ns>/aligned_depth_to_color/image_raw and sensor_msgs/CameraInfo on <ns>/color/camera_info, all three with
// the same stamp, best effort (the sensor-data QoS), at --rate Hz; with ros1: the same topics through roscpp on the
// master at ROS_MASTER_URI. With it, the edge node's ros2: source runs
// without a camera.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/stop_signal.hpp"
#include "drivers/camera/ros2/camera_topic_types.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/image_topics.hpp"
#include "drivers/clock/clock.hpp"
#include "drivers/dds/dds.hpp"
#include "grconv-camera-replay/bad_frames.hpp"
#include "model/base/error.hpp"
#ifdef GRCONV_WITH_ROS1
#include "drivers/ros1/ros1_image_topics.hpp"
#endif

namespace {

// A stop signal also ends the source's wait for its next frame (its pacer), not only the publishing loop.
grconv::camera::FrameSource* g_source = nullptr;
void stop_source() {
  if (g_source) g_source->stop();
}

constexpr grconv::dds::QosSpec kSensorDataQos{grconv::dds::Reliability::best_effort, grconv::dds::Durability::volatile_,
                                              5};

std::string dds_topic(const std::string& t) { return "rt" + (t.starts_with('/') ? t : "/" + t); }

void set_header(grconv_camera_dds__Header_& h, int64_t stamp_ns, const std::string& frame_id) {
  h.stamp.sec = int32_t(stamp_ns / 1'000'000'000);
  h.stamp.nanosec = uint32_t(stamp_ns % 1'000'000'000);
  h.frame_id = const_cast<char*>(frame_id.c_str());  // the sample only borrows it
}

// The frames' pixels as the message carries them (no copy for rgb8 from a continuous image).
struct Encoder {
  std::string colour_encoding = "rgb8", depth_encoding = "16UC1";
  std::vector<uint8_t> colour_bytes, depth_bytes;

  void colour(const cv::Mat& rgb, grconv::camera::CameraImage& m) {
    const size_t w = size_t(rgb.cols), h = size_t(rgb.rows);
    const size_t channels = colour_encoding == "rgba8" ? 4 : 3;
    colour_bytes.resize(w * h * channels);
    for (size_t r = 0; r < h; ++r) {
      const uint8_t* in = rgb.ptr<uint8_t>(int(r));
      uint8_t* out = colour_bytes.data() + r * w * channels;
      for (size_t c = 0; c < w; ++c, in += 3, out += channels) {
        const bool bgr = colour_encoding == "bgr8";
        out[0] = bgr ? in[2] : in[0];
        out[1] = in[1];
        out[2] = bgr ? in[0] : in[2];
        if (channels == 4) out[3] = 255;
      }
    }
    fill(m, rgb, colour_encoding, uint32_t(w * channels), colour_bytes);
  }

  void depth(const cv::Mat& metres, grconv::camera::CameraImage& m) {
    const size_t w = size_t(metres.cols), h = size_t(metres.rows);
    const bool mm = depth_encoding == "16UC1";
    depth_bytes.resize(w * h * (mm ? 2 : 4));
    for (size_t r = 0; r < h; ++r) {
      const float* in = metres.ptr<float>(int(r));
      uint8_t* out = depth_bytes.data() + r * w * (mm ? 2 : 4);
      if (!mm) {
        std::memcpy(out, in, w * 4);
        continue;
      }
      for (size_t c = 0; c < w; ++c) {
        const float v = in[c] * 1000.f;  // no depth (NaN, <= 0, beyond 65.535 m) is 0, as drivers send it
        const uint16_t u = std::isfinite(v) && v > 0 && v < 65535.5f ? uint16_t(std::lround(v)) : 0;
        std::memcpy(out + 2 * c, &u, 2);
      }
    }
    fill(m, metres, depth_encoding, uint32_t(w * (mm ? 2 : 4)), depth_bytes);
  }

  static void fill(grconv::camera::CameraImage& m, const cv::Mat& image, const std::string& encoding, uint32_t step,
                   std::vector<uint8_t>& bytes) {
    m.width = uint32_t(image.cols);
    m.height = uint32_t(image.rows);
    m.encoding = const_cast<char*>(encoding.c_str());
    m.is_bigendian = 0;
    m.step = step;
    m.data._buffer = bytes.data();
    m.data._length = m.data._maximum = uint32_t(bytes.size());
    m.data._release = false;
  }
};

void fill_camera_info(const grconv::calib::CameraIntrinsics& k, grconv::camera::CameraInfoSample& m,
                      double* d_storage) {
  m.width = uint32_t(k.width);
  m.height = uint32_t(k.height);
  m.distortion_model = const_cast<char*>("plumb_bob");
  std::copy(k.distortion.begin(), k.distortion.end(), d_storage);
  m.d._buffer = d_storage;
  m.d._length = m.d._maximum = 5;
  m.d._release = false;
  const double K[9] = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double P[12] = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  std::copy(K, K + 9, m.k);
  std::copy(R, R + 9, m.r);
  std::copy(P, P + 12, m.p);
  m.binning_x = m.binning_y = 0;
  m.roi = {};
}

grconv::camera::ImageView image_view(const grconv::camera::CameraImage& m, int64_t stamp, const std::string& frame_id) {
  grconv::camera::ImageView v;
  v.stamp_ns = stamp;
  v.frame_id = frame_id;
  v.width = m.width;
  v.height = m.height;
  v.step = m.step;
  v.encoding = m.encoding;
  v.data = m.data._buffer;
  v.size = m.data._length;
  return v;
}

#ifdef GRCONV_WITH_ROS1
// The same frames over roscpp (TCPROS) on the master at ROS_MASTER_URI.
int publish_ros1(grconv::camera::FrameSource& source, const grconv::camera::ImageTopics& topics,
                 const std::string& frame_id, const std::string& colour_encoding, const std::string& depth_encoding,
                 double wait_s, bool verbose, grconv::replay::BadFrames& bad) {
  grconv::ros1::Ros1ImagePublisher publisher(topics.colour, topics.depth, topics.camera_info);
  g_source = &source;
  grconv::program::stop_on_signals(stop_source);
  if (wait_s > 0) {
    const int64_t deadline = grconv::clock::monotonic_ns() + int64_t(wait_s * 1e9);
    while (publisher.subscribers() == 0 && grconv::clock::monotonic_ns() < deadline &&
           !grconv::program::stop_requested())
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  std::fprintf(stderr, "grconv-camera-replay: %s -> ROS 1 %s, %s, %s\n", source.describe().c_str(),
               topics.colour.c_str(), topics.depth.c_str(), topics.camera_info.c_str());
  Encoder encoder{colour_encoding, depth_encoding, {}, {}};
  grconv::camera::Frame frame;
  grconv::camera::CameraImage colour{}, depth{};
  uint64_t published = 0;
  while (!grconv::program::stop_requested() && source.next(frame)) {
    const int64_t stamp = bad.stamp(published, grconv::clock::wall_ns());
    const std::string id = bad.frame_id(published, frame_id, true);
    bad.patch_depth(published, frame.image.depth);
    encoder.colour(frame.image.rgb, colour);
    encoder.depth(frame.image.depth, depth);
    const std::vector<uint8_t>& colour_bytes = bad.colour_bytes(published, encoder.colour_bytes);
    grconv::ros1::CameraInfoOut info;
    const auto& k = frame.intrinsics;
    info.width = uint32_t(k.width);
    info.height = uint32_t(k.height);
    const double K[9] = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    std::copy(K, K + 9, info.k);
    std::copy(k.distortion.begin(), k.distortion.end(), info.d);
    grconv::camera::ImageView colour_view = image_view(colour, stamp, id);
    colour_view.data = colour_bytes.data();
    colour_view.size = colour_bytes.size();
    publisher.publish(colour_view, image_view(depth, stamp, id), info);
    ++published;
    if (verbose)
      std::fprintf(stderr, "grconv-camera-replay: published %s %lld\n", frame.name.c_str(), (long long)stamp);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::fprintf(stderr, "grconv-camera-replay: %llu frames published\n", (unsigned long long)published);
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grconv-camera-replay: publish a folder of RGB-D frames as a ROS 2 camera driver does"};
  std::string to, folder, frame_id = "camera_color_optical_frame", colour_encoding = "rgb8", depth_encoding = "16UC1";
  grconv::camera::SourceOptions options;
  int64_t frames = -1;
  bool loop = false;
  double wait_s = 0;
  int domain = -1;
  bool verbose = false;
  app.add_option("--to", to,
                 "ros2:NAMESPACE (topics <ns>/color/image_raw, <ns>/aligned_depth_to_color/image_raw, "
                 "<ns>/color/camera_info; the ros2 source's ,color= ,depth= ,info= options too)")
      ->required();
  app.add_option("folder", folder, "Frames: DIR (replay layout), cornell:DIR, jacquard:DIR or replay:DIR")->required();
  app.add_option("--rate", options.rate_hz, "Frames per second")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  app.add_flag("--loop", loop, "Start over at the end of the folder");
  app.add_option("--frames", frames, "Stop after this many frames");
  app.add_option("--depth-encoding", depth_encoding, "16UC1 (millimetres) or 32FC1 (metres)")
      ->check(CLI::IsMember({"16UC1", "32FC1"}))
      ->capture_default_str();
  app.add_option("--color-encoding", colour_encoding, "rgb8, bgr8 or rgba8")
      ->check(CLI::IsMember({"rgb8", "bgr8", "rgba8"}))
      ->capture_default_str();
  app.add_option("--frame-id", frame_id, "header.frame_id of every message")->capture_default_str();
  app.add_option("--intrinsics", options.intrinsics_path,
                 "Camera intrinsics JSON (default: the folder's, else nominal)");
  app.add_option("--depth-scale", options.depth_scale, "Metres per unit of 16-bit depth PNGs")->capture_default_str();
  app.add_option("--wait-for-subscriber", wait_s, "Wait up to this many seconds for a subscriber before publishing");
  app.add_option("--domain", domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")->check(CLI::Range(0, 232));
  app.add_flag("--verbose,-v", verbose, "Print \"published <frame> <stamp ns>\" for every frame on stderr");
  std::string bad_case;
  grconv::replay::BadFrames bad;
  app.add_option("--bad", bad_case,
                 std::string("Craft a bad message into the stream, for tests: ") + grconv::replay::bad_case_names());
  app.add_option("--bad-at", bad.at, "The first frame (from 0) that --bad changes")->capture_default_str();
  app.add_option("--bad-count", bad.count, "How many frames --bad changes")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    const bool ros1 = to.starts_with("ros1:");
    if (!bad_case.empty()) bad.bad = grconv::replay::parse_bad_case(bad_case);
    if (bad.bad == grconv::replay::BadCase::stamp_beyond_int32 && !ros1)
      throw grconv::Error("--bad stamp-beyond-int32: only ROS 1 stamps have uint32 seconds");
    if (!to.starts_with("ros2:") && !ros1)
      throw grconv::Error("--to '" + to + "': expected ros2:NAMESPACE or ros1:NAMESPACE");
#ifndef GRCONV_WITH_ROS1
    if (ros1) throw grconv::Error("--to ros1: this build has no roscpp (GRCONV_WITH_ROS1=OFF)");
#endif
    const grconv::camera::ImageTopics topics = grconv::camera::parse_image_topics(to.substr(5));
    options.max_frames = frames;
    options.loop = loop || (frames >= 0);
    options.crop = grconv::camera::CropMode::centre;
    options.log = [](const std::string& line) { std::fprintf(stderr, "grconv-camera-replay: %s\n", line.c_str()); };
    const std::string spec = folder.find(':') == std::string::npos ? "replay:" + folder : folder;
    if (!(spec.starts_with("replay:") || spec.starts_with("cornell:") || spec.starts_with("jacquard:")))
      throw grconv::Error("'" + folder + "': expected DIR, replay:DIR, cornell:DIR or jacquard:DIR");
    auto source = grconv::camera::open_source(spec, options);
#ifdef GRCONV_WITH_ROS1
    if (ros1) return publish_ros1(*source, topics, frame_id, colour_encoding, depth_encoding, wait_s, verbose, bad);
#endif

    grconv::dds::ensure_dds_config();
    grconv::dds::Participant participant(domain >= 0 ? uint32_t(domain) : grconv::dds::default_domain());
    grconv::dds::RawWriter colour_writer(participant, grconv::camera::ros_image_type(), dds_topic(topics.colour),
                                         kSensorDataQos);
    grconv::dds::RawWriter depth_writer(participant, grconv::camera::ros_image_type(), dds_topic(topics.depth),
                                        kSensorDataQos);
    grconv::dds::RawWriter info_writer(participant, grconv::camera::ros_camera_info_type(),
                                       dds_topic(topics.camera_info), kSensorDataQos);
    g_source = source.get();
    grconv::program::stop_on_signals(stop_source);
    if (wait_s > 0 && colour_writer.wait_for_readers(1, std::chrono::milliseconds(int64_t(wait_s * 1000))))
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the depth and info readers match too
    std::fprintf(stderr, "grconv-camera-replay: %s -> %s, %s, %s (DDS domain %u)\n", source->describe().c_str(),
                 topics.colour.c_str(), topics.depth.c_str(), topics.camera_info.c_str(), participant.domain());

    Encoder encoder{colour_encoding, depth_encoding, {}, {}};
    grconv::camera::Frame frame;
    grconv::camera::CameraImage colour{}, depth{};
    grconv::camera::CameraInfoSample info{};
    double d[5];
    uint64_t published = 0;
    while (!grconv::program::stop_requested() && source->next(frame)) {
      const int64_t stamp = bad.stamp(published, grconv::clock::wall_ns());
      const std::string id = bad.frame_id(published, frame_id, false);
      bad.patch_depth(published, frame.image.depth);
      fill_camera_info(frame.intrinsics, info, d);
      encoder.colour(frame.image.rgb, colour);
      encoder.depth(frame.image.depth, depth);
      const std::vector<uint8_t>& colour_bytes = bad.colour_bytes(published, encoder.colour_bytes);
      colour.data._buffer = const_cast<uint8_t*>(colour_bytes.data());
      colour.data._length = colour.data._maximum = uint32_t(colour_bytes.size());
      for (auto* h : {&info.header, &colour.header, &depth.header}) set_header(*h, stamp, id);
      info_writer.write(&info);
      colour_writer.write(&colour);
      depth_writer.write(&depth);
      ++published;
      if (verbose)
        std::fprintf(stderr, "grconv-camera-replay: published %s %lld\n", frame.name.c_str(), (long long)stamp);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last fragments leave the socket
    std::fprintf(stderr, "grconv-camera-replay: %llu frames published\n", (unsigned long long)published);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-camera-replay: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
