// Writes the seed corpora of the camera and ROS 1 fuzz targets (fuzz/corpus/<target>/) from real messages: the
// bundled scenes' frames (scenes/pcd000Nr.png and d.tiff, cropped to 32x24 around the centre to keep the files
// small, with camera.json's intrinsics moved to the crop) serialised by roscpp and by Cyclone as our publishers
// fill them (grconv-camera-replay: rgb8 / bgr8 / rgba8, 16UC1 millimetres or 32FC1 metres, plumb_bob
// CameraInfo); V4L2 buffers made from the same frames (YUYV by BT.601, MJPEG by OpenCV's JPEG encoder, Z16
// millimetres); Baxter's joint, robot and gripper states as the robot sends them. Usage:
//   cmake --build build/asan --target make_camera_corpus && build/asan/fuzz/make_camera_corpus fuzz/corpus
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/camera/v4l2_stream.hpp"
#include "fuzz/camera_wire.hpp"
#include "fuzz/ros1_wire.hpp"

namespace fs = std::filesystem;
using namespace grconv;

namespace {

fs::path g_root;
constexpr int kW = 32, kH = 24;
constexpr int64_t kPeriod = 33'333'333;                // 30 Hz
constexpr int64_t kStart = 1'766'620'800'000'000'000;  // 2025-12-25 00:00 UTC
const std::string kFrameId = "camera_color_optical_frame";

using Bytes = std::vector<uint8_t>;

void put(const std::string& target, const std::string& name, const Bytes& bytes) {
  const fs::path dir = g_root / target;
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}
Bytes prefixed(uint8_t prefix, const Bytes& body) {
  Bytes out{prefix};
  out.insert(out.end(), body.begin(), body.end());
  return out;
}
// One record of a message sequence: topic byte, 16-bit little-endian length, body.
void append_record(Bytes& out, uint8_t topic, const Bytes& body) {
  if (body.size() > 0xffff) throw Error("seed message too long");
  out.push_back(topic);
  out.push_back(uint8_t(body.size() & 0xff));
  out.push_back(uint8_t(body.size() >> 8));
  out.insert(out.end(), body.begin(), body.end());
}

// A scene's frame cropped: RGB (R, G, B) CV_8UC3 and depth CV_32FC1 metres, with its intrinsics.
struct Scene {
  cv::Mat rgb, depth;
  double k[9] = {};
  double d[5] = {};
};

Scene scene(int index) {
  char stem[64];
  std::snprintf(stem, sizeof stem, "%s/scenes/pcd%04d", GRCONV_SOURCE_DIR, index);
  const cv::Mat bgr = cv::imread(std::string(stem) + "r.png", cv::IMREAD_COLOR);
  cv::Mat depth = cv::imread(std::string(stem) + "d.tiff", cv::IMREAD_UNCHANGED);
  if (bgr.empty() || depth.empty()) throw Error(std::string(stem) + ": cannot read the scene");
  if (depth.type() != CV_32FC1) throw Error(std::string(stem) + "d.tiff: expected float32 metres");
  // camera.json: fx = fy = 600, cx = 319.5, cy = 239.5 at 640x480; the crop is centred on the principal point.
  const int left = 320 - kW / 2, top = 240 - kH / 2;
  const cv::Rect roi(left, top, kW, kH);
  Scene s;
  cv::Mat rgb;
  cv::cvtColor(bgr(roi), rgb, cv::COLOR_BGR2RGB);
  s.rgb = rgb;
  s.depth = depth(roi).clone();
  const double k[9] = {600, 0, 319.5 - left, 0, 600, 239.5 - top, 0, 0, 1};
  std::copy(k, k + 9, s.k);
  return s;
}

// The pixels as grconv-camera-replay's encoder puts them in a message.
Bytes colour_bytes(const cv::Mat& rgb, const std::string& encoding, size_t padding = 0) {
  const size_t channels = encoding == "rgba8" ? 4 : 3;
  const size_t step = size_t(rgb.cols) * channels + padding;
  Bytes out(step * size_t(rgb.rows), 0);
  for (int r = 0; r < rgb.rows; ++r) {
    const uint8_t* in = rgb.ptr<uint8_t>(r);
    uint8_t* o = out.data() + size_t(r) * step;
    for (int c = 0; c < rgb.cols; ++c, in += 3, o += channels) {
      const bool bgr = encoding == "bgr8";
      o[0] = bgr ? in[2] : in[0];
      o[1] = in[1];
      o[2] = bgr ? in[0] : in[2];
      if (channels == 4) o[3] = 255;
    }
  }
  return out;
}
Bytes depth_bytes(const cv::Mat& metres, bool millimetres) {
  Bytes out(size_t(metres.total()) * (millimetres ? 2 : 4));
  for (int r = 0; r < metres.rows; ++r) {
    const float* in = metres.ptr<float>(r);
    for (int c = 0; c < metres.cols; ++c) {
      uint8_t* o = out.data() + (size_t(r) * metres.cols + c) * (millimetres ? 2 : 4);
      if (!millimetres) {
        std::memcpy(o, &in[c], 4);
        continue;
      }
      const float v = in[c] * 1000.f;  // no depth (NaN, <= 0, beyond 65.535 m) is 0, as drivers send it
      const uint16_t u = std::isfinite(v) && v > 0 && v < 65535.5f ? uint16_t(std::lround(v)) : 0;
      std::memcpy(o, &u, 2);
    }
  }
  return out;
}

camera::ImageView image(int64_t stamp, const std::string& encoding, uint32_t step, const Bytes& pixels) {
  camera::ImageView v;
  v.stamp_ns = stamp;
  v.frame_id = kFrameId;
  v.width = kW;
  v.height = kH;
  v.step = step;
  v.encoding = encoding;
  v.data = pixels.data();
  v.size = pixels.size();
  return v;
}

Bytes ros1_colour(const Scene& s, int64_t stamp, const std::string& encoding, size_t padding = 0) {
  const Bytes px = colour_bytes(s.rgb, encoding, padding);
  return fuzz::ros1_serialize_image(image(stamp, encoding, uint32_t(px.size() / kH), px));
}
Bytes ros1_depth(const Scene& s, int64_t stamp, bool millimetres) {
  const Bytes px = depth_bytes(s.depth, millimetres);
  return fuzz::ros1_serialize_image(image(stamp, millimetres ? "16UC1" : "32FC1", kW * (millimetres ? 2 : 4), px));
}
Bytes ros1_info(const Scene& s, int64_t stamp) {
  return fuzz::ros1_serialize_camera_info(stamp, kFrameId, kW, kH, s.k, s.d);
}

void ros1_camera_seeds(const std::vector<Scene>& scenes) {
  const Scene& s = scenes[0];
  put("ros1_camera", "colour_rgb8", prefixed(0, ros1_colour(s, kStart, "rgb8")));
  put("ros1_camera", "colour_bgr8", prefixed(0, ros1_colour(s, kStart, "bgr8")));
  put("ros1_camera", "colour_rgba8", prefixed(0, ros1_colour(s, kStart, "rgba8")));
  put("ros1_camera", "colour_rgb8_padded_rows", prefixed(0, ros1_colour(scenes[1], kStart, "rgb8", 4)));
  put("ros1_camera", "depth_16UC1", prefixed(1, ros1_depth(s, kStart, true)));
  put("ros1_camera", "depth_32FC1", prefixed(1, ros1_depth(scenes[1], kStart, false)));
  put("ros1_camera", "camera_info", prefixed(2, ros1_info(s, kStart)));
}

// Pairer settings byte: crop mode (bits 0-1: automatic, centre, dataset), crop size (bits 2-3: 8, 16, 24, 224),
// nominal rate (bits 4-5: 30, 15, 60, 6 Hz).
void pairing_seeds(const std::vector<Scene>& scenes) {
  auto stream = [&](uint8_t settings, bool millimetres, const std::string& encoding, bool depth_first) {
    Bytes out{settings};
    for (size_t i = 0; i < scenes.size(); ++i) {
      const int64_t stamp = kStart + int64_t(i) * kPeriod;
      append_record(out, 2, ros1_info(scenes[i], stamp));
      const Bytes colour = ros1_colour(scenes[i], stamp, encoding);
      const Bytes depth = ros1_depth(scenes[i], stamp + (depth_first ? -2'000'000 : 1'000'000), millimetres);
      append_record(out, depth_first ? 1 : 0, depth_first ? depth : colour);
      append_record(out, depth_first ? 0 : 1, depth_first ? colour : depth);
    }
    return out;
  };
  put("camera_pairing", "stream_rgb8_16UC1_centre16", stream(0x05, true, "rgb8", false));
  put("camera_pairing", "stream_bgr8_32FC1_auto24", stream(0x08, false, "bgr8", true));
  put("camera_pairing", "stream_rgba8_16UC1_dataset8_15hz", stream(0x12, true, "rgba8", false));
  // A colour frame whose depth never comes, then the stream goes on (the unpaired one is dropped).
  Bytes gap{0x05};
  append_record(gap, 2, ros1_info(scenes[0], kStart));
  append_record(gap, 0, ros1_colour(scenes[0], kStart, "rgb8"));
  append_record(gap, 0, ros1_colour(scenes[1], kStart + kPeriod, "rgb8"));
  append_record(gap, 1, ros1_depth(scenes[1], kStart + kPeriod, true));
  put("camera_pairing", "stream_unpaired_colour", gap);
}

// Header bytes of fuzz_v4l2_frames: format index (YUYV, MJPEG, RGB24, BGR24, Z16), width - 1, height - 1,
// bytes per line (0: packed; else the row + value - 9).
Bytes v4l2_header(uint8_t format, uint8_t line) { return {format, kW - 1, kH - 1, line}; }

Bytes yuyv(const cv::Mat& rgb, size_t padding) {  // BT.601, two pixels share U and V
  const size_t step = size_t(rgb.cols) * 2 + padding;
  Bytes out(step * size_t(rgb.rows), 0);
  auto clamp = [](double v) { return uint8_t(std::clamp(std::lround(v), 0L, 255L)); };
  for (int r = 0; r < rgb.rows; ++r) {
    for (int c = 0; c < rgb.cols; c += 2) {
      const uint8_t* p = rgb.ptr<uint8_t>(r) + size_t(c) * 3;
      double y[2], u = 0, v = 0;
      for (int i = 0; i < 2; ++i) {
        const double R = p[3 * i], G = p[3 * i + 1], B = p[3 * i + 2];
        y[i] = 0.299 * R + 0.587 * G + 0.114 * B;
        u += 0.5 * (-0.168736 * R - 0.331264 * G + 0.5 * B + 128);
        v += 0.5 * (0.5 * R - 0.418688 * G - 0.081312 * B + 128);
      }
      uint8_t* o = out.data() + size_t(r) * step + size_t(c) * 2;
      o[0] = clamp(y[0]);
      o[1] = clamp(u);
      o[2] = clamp(y[1]);
      o[3] = clamp(v);
    }
  }
  return out;
}

void v4l2_seeds(const std::vector<Scene>& scenes) {
  auto with = [](Bytes header, const Bytes& buffer) {
    header.insert(header.end(), buffer.begin(), buffer.end());
    return header;
  };
  const Scene& s = scenes[0];
  put("v4l2_frames", "yuyv", with(v4l2_header(0, 0), yuyv(s.rgb, 0)));
  put("v4l2_frames", "yuyv_padded_rows", with(v4l2_header(0, 9 + 16), yuyv(scenes[1].rgb, 16)));
  cv::Mat bgr;
  cv::cvtColor(s.rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> jpeg;
  if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90})) throw Error("JPEG encoding failed");
  put("v4l2_frames", "mjpeg", with(v4l2_header(1, 0), jpeg));
  // What V4l2Colour.EmptyMjpegBufferIsAShortFrameNotAnOpenCvAssert and
  // V4l2Colour.MjpegFrameOfAnotherSizeOrFormatIsRefusedBeforeDecoding keep: an empty buffer (cv::imdecode
  // asserted on it) and the JPEG's frame header claiming 30000x30000 (imdecode would allocate for it).
  put("v4l2_frames", "regression_mjpeg_empty", v4l2_header(1, 0));
  Bytes huge = jpeg;
  size_t at = 2;
  while (at + 9 < huge.size() && !(huge[at] == 0xff && huge[at + 1] >= 0xc0 && huge[at + 1] <= 0xc2))
    at += 2 + (size_t(huge[at + 2]) << 8 | huge[at + 3]);
  if (at + 9 >= huge.size()) throw Error("no JPEG frame header");
  huge[at + 5] = huge[at + 7] = 30000 >> 8;
  huge[at + 6] = huge[at + 8] = 30000 & 0xff;
  put("v4l2_frames", "regression_mjpeg_claims_30000x30000", with(v4l2_header(1, 0), huge));
  put("v4l2_frames", "rgb24", with(v4l2_header(2, 0), colour_bytes(s.rgb, "rgb8")));
  put("v4l2_frames", "bgr24", with(v4l2_header(3, 0), colour_bytes(scenes[2].rgb, "bgr8")));
  put("v4l2_frames", "z16", with(v4l2_header(4, 0), depth_bytes(s.depth, true)));
  put("v4l2_frames", "z16_scene2", with(v4l2_header(4, 0), depth_bytes(scenes[2].depth, true)));
}

// Baxter's /robot/joint_states carries the head, both arms and the torso, sorted by name.
const std::vector<std::string> kBaxterJoints = {"head_nod", "head_pan", "left_e0",  "left_e1",  "left_s0",  "left_s1",
                                                "left_w0",  "left_w1",  "left_w2",  "right_e0", "right_e1", "right_s0",
                                                "right_s1", "right_w0", "right_w1", "right_w2", "torso_t0"};

Bytes joint_state(int64_t stamp, double offset) {
  std::vector<double> q(kBaxterJoints.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = 0.1 * double(i % 7) - 0.3 + offset;  // within every joint's range
  return fuzz::ros1_serialize_joint_state(stamp, kBaxterJoints, q);
}

void baxter_seeds() {
  fuzz::Ros1AssemblyState enabled;
  enabled.ready = enabled.enabled = true;
  fuzz::Ros1GripperState gripper;
  gripper.stamp_ns = kStart;
  gripper.id = 65664;  // the electric gripper's id
  gripper.command_sender = "grconv_controller";
  for (const uint8_t limb : {0, 1}) {
    Bytes out{limb};
    append_record(out, 1, fuzz::ros1_serialize_assembly_state(enabled));
    fuzz::Ros1GripperState g = gripper;
    g.calibrated = 0;  // not yet: the robot asks for calibrate
    append_record(out, 2, fuzz::ros1_serialize_end_effector_state(g));
    for (int i = 0; i < 4; ++i) append_record(out, 0, joint_state(kStart + i * 10'000'000, 0.01 * i));
    g.calibrated = 1;
    g.position = 42.5f;
    g.moving = 1;
    append_record(out, 2, fuzz::ros1_serialize_end_effector_state(g));
    put("ros1_baxter", limb ? "right_enabled_running" : "left_enabled_running", out);
  }
  Bytes estop{0};
  append_record(estop, 1, fuzz::ros1_serialize_assembly_state(enabled));
  append_record(estop, 0, joint_state(kStart, 0));
  fuzz::Ros1AssemblyState stopped;
  stopped.stopped = true;
  stopped.estop_button = 1;  // pressed
  stopped.estop_source = 1;  // the user
  append_record(estop, 1, fuzz::ros1_serialize_assembly_state(stopped));
  append_record(estop, 0, joint_state(kStart + 10'000'000, 0.02));
  put("ros1_baxter", "left_estop", estop);
  Bytes disabled{0};
  append_record(disabled, 1, fuzz::ros1_serialize_assembly_state(enabled));
  append_record(disabled, 1, fuzz::ros1_serialize_assembly_state(fuzz::Ros1AssemblyState{}));
  put("ros1_baxter", "left_disabled", disabled);
}

// As grconv-camera-replay fills its samples (set_header, Encoder, fill_camera_info).
void dds_seeds(const std::vector<Scene>& scenes) {
  fuzz::CameraWireTypes types;
  auto header = [](auto& h, int64_t stamp) {
    h.stamp.sec = int32_t(stamp / 1'000'000'000);
    h.stamp.nanosec = uint32_t(stamp % 1'000'000'000);
    h.frame_id = const_cast<char*>(kFrameId.c_str());
  };
  auto image_sample = [&](const std::string& encoding, uint32_t step, Bytes& pixels) {
    camera::CameraImage m{};
    header(m.header, kStart);
    m.width = kW;
    m.height = kH;
    m.encoding = const_cast<char*>(encoding.c_str());
    m.step = step;
    m.data._buffer = pixels.data();
    m.data._length = m.data._maximum = uint32_t(pixels.size());
    m.data._release = false;
    return types.image.serialize(&m);
  };
  for (const std::string encoding : {"rgb8", "bgr8", "rgba8"}) {
    Bytes px = colour_bytes(scenes[0].rgb, encoding);
    put("dds_camera", "colour_" + encoding, prefixed(0, image_sample(encoding, uint32_t(px.size() / kH), px)));
  }
  Bytes mm = depth_bytes(scenes[0].depth, true), metres = depth_bytes(scenes[1].depth, false);
  put("dds_camera", "depth_16UC1", prefixed(1, image_sample("16UC1", kW * 2, mm)));
  put("dds_camera", "depth_32FC1", prefixed(1, image_sample("32FC1", kW * 4, metres)));
  camera::CameraInfoSample info{};
  header(info.header, kStart);
  info.width = kW;
  info.height = kH;
  info.distortion_model = const_cast<char*>("plumb_bob");
  double d[5] = {};
  info.d._buffer = d;
  info.d._length = info.d._maximum = 5;
  info.d._release = false;
  const Scene& s = scenes[0];
  std::copy(s.k, s.k + 9, info.k);
  const double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double P[12] = {s.k[0], 0, s.k[2], 0, 0, s.k[4], s.k[5], 0, 0, 0, 1, 0};
  std::copy(R, R + 9, info.r);
  std::copy(P, P + 12, info.p);
  put("dds_camera", "camera_info", prefixed(2, types.camera_info.serialize(&info)));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus folder>\n", argv[0]);
    return 2;
  }
  g_root = argv[1];
  try {
    const std::vector<Scene> scenes = {scene(0), scene(1), scene(2)};
    ros1_camera_seeds(scenes);
    pairing_seeds(scenes);
    v4l2_seeds(scenes);
    baxter_seeds();
    dds_seeds(scenes);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_camera_corpus: %s\n", e.what());
    return 1;
  }
  return 0;
}
