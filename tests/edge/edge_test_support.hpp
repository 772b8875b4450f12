#pragma once
// Helpers for the edge tests: frame fixtures on disk and small random models. What the process tests of other
// areas share too (the loopback DDS set-up, the programs as child processes, JSON lines, polling) is in
// tests/common/, included here.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/child_process.hpp"
#include "common/eventually.hpp"
#include "common/json_lines.hpp"
#include "common/loopback_dds.hpp"
#include "common/program_test.hpp"
#include "common/shared_data.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/graph/architecture.hpp"

extern char** environ;

namespace grconv::testing {

using Process = ChildProcess;

// Runs a program to completion; returns its exit status and fills `output` with stdout + stderr.
inline int run_program(const std::vector<std::string>& args, const std::string& scratch_dir,
                       std::string* output = nullptr, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  static int counter = 0;
  const std::string base = scratch_dir + "/run" + std::to_string(counter++);
  Process p(args, base + ".out", base + ".err");
  const int code = p.wait(timeout);
  if (output) *output = p.out() + p.err();
  return code;
}

// Random GR-ConvNet3 float weights (fan-in scaled, identity batch norm, deterministic). pos_bias lifts the Q
// map so an untrained network still yields peaks above the 0.2 threshold.
inline ModelWeights random_weights(const Architecture& arch, uint32_t seed, float pos_bias = 0.5f) {
  ModelWeights w;
  w.arch = arch;
  std::mt19937 rng(seed);
  for (const auto& [key, shape] : expected_tensor_shapes(arch)) {
    Tensor t(shape);
    const bool is_bn = key.starts_with("bn") || key.find(".bn") != std::string::npos;
    if (key.ends_with(".weight") && !is_bn) {
      const int64_t fan_in = shape[1] * shape[2] * shape[3];
      std::normal_distribution<float> d(0.f, std::sqrt(2.f / float(fan_in)));
      for (int64_t i = 0; i < t.numel(); ++i) t.data[i] = d(rng);
    } else if (key.ends_with("running_var") || (is_bn && key.ends_with(".weight"))) {
      for (int64_t i = 0; i < t.numel(); ++i) t.data[i] = 1.f;
    } else {
      for (int64_t i = 0; i < t.numel(); ++i) t.data[i] = 0.f;
    }
    if (key == "pos_output.bias") t.data[0] = pos_bias;
    w.tensors.emplace(key, std::move(t));
  }
  return w;
}

inline std::string write_random_model(const std::string& path, int channels, uint32_t seed, int input_channels = 4) {
  write_model_file(path, make_float_model_file(random_weights({channels, input_channels, 4}, seed)));
  return path;
}

// A 640×480 tabletop-like frame: a textured background and a few boxes standing out in colour and depth.
inline void make_scene(uint32_t seed, cv::Mat& rgb, cv::Mat& depth, int width = 640, int height = 480) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> colour(0, 255), px(40, width - 140), py(40, height - 140), size(30, 110);
  rgb.create(height, width, CV_8UC3);
  depth.create(height, width, CV_32FC1);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(uint8_t(120 + (r * 7 + c * 3) % 40), uint8_t(110 + (r + c) % 30), 100);
      depth.at<float>(r, c) = 0.70f + 0.0001f * float(r);
    }
  for (int i = 0; i < 3; ++i) {
    const cv::Rect box(px(rng), py(rng), size(rng), size(rng));
    rgb(box).setTo(cv::Scalar(colour(rng), colour(rng), colour(rng)));
    depth(box).setTo(0.70f - 0.02f * float(1 + i));
  }
  for (int i = 0; i < 200; ++i) depth.at<float>(py(rng), px(rng)) = 0.f;  // missing pixels, as a sensor has
}

// Writes <dir>/<stem>r.png (RGB given in R,G,B order) and <dir>/<stem>d.tiff (float32 metres).
inline void write_frame(const std::string& dir, const std::string& stem, const cv::Mat& rgb, const cv::Mat& depth) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  ASSERT_TRUE(cv::imwrite(dir + "/" + stem + "r.png", bgr));
  ASSERT_TRUE(cv::imwrite(dir + "/" + stem + "d.tiff", depth));
}

// `count` frames in `dir` for a replay: source: frame10_, frame11_, ... of make_scene(seed0), make_scene(seed0 + 1),
// ...
inline void write_scene_frames(const std::string& dir, int count, uint32_t seed0, int width = 640, int height = 480) {
  for (int i = 0; i < count; ++i) {
    cv::Mat rgb, depth;
    make_scene(seed0 + uint32_t(i), rgb, depth, width, height);
    write_frame(dir, "frame" + std::to_string(10 + i) + "_", rgb, depth);
  }
}

// The models the process tests run: the small random one as float, and the same quantized to int8 by the
// project's quantizer (`grconv quantize`), so both paths through grconv-edge are exercised natively.
enum class ModelKind { float32, int8 };
inline const char* to_string(ModelKind kind) { return kind == ModelKind::float32 ? "float" : "int8"; }
inline std::string model_kind_name(const ::testing::TestParamInfo<ModelKind>& info) { return to_string(info.param); }

// A float32 [n, h, w] tensor as a .npy file (the calibration input format of `grconv quantize`).
inline void write_npy_f32(const std::string& path, const std::vector<float>& data, int n, int h, int w) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(n) + ", " +
                       std::to_string(h) + ", " + std::to_string(w) + "), }";
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::ofstream f(path, std::ios::binary);
  const uint16_t len = uint16_t(header.size());
  f.write("\x93NUMPY\x01\x00", 8);
  f.write(reinterpret_cast<const char*>(&len), 2);
  f << header;
  f.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size() * sizeof(float)));
}

// The network input the edge node makes of a make_scene frame (centre 224 crop: depth − its mean clipped to
// ±1, holes at the mean; colour /255 − its mean), close enough to calibrate on.
inline std::vector<float> scene_network_input(uint32_t seed) {
  cv::Mat rgb, depth;
  make_scene(seed, rgb, depth);
  const cv::Rect crop(208, 128, 224, 224);
  const cv::Mat d = depth(crop), c = rgb(crop);
  std::vector<float> x(size_t(4 * 224 * 224));
  double dsum = 0, csum = 0;
  int valid = 0;
  for (int r = 0; r < 224; ++r)
    for (int k = 0; k < 224; ++k) {
      const float v = d.at<float>(r, k);
      if (v > 0) dsum += v, ++valid;
      for (int ch = 0; ch < 3; ++ch) csum += c.at<cv::Vec3b>(r, k)[ch] / 255.0;
    }
  const double dmean = dsum / std::max(1, valid), cmean = csum / (3.0 * 224 * 224);
  for (int r = 0; r < 224; ++r)
    for (int k = 0; k < 224; ++k) {
      const float v = d.at<float>(r, k);
      x[size_t(r * 224 + k)] = v > 0 ? std::clamp(float(v - dmean), -1.f, 1.f) : 0.f;
      for (int ch = 0; ch < 3; ++ch)
        x[size_t((1 + ch) * 224 * 224 + r * 224 + k)] = float(c.at<cv::Vec3b>(r, k)[ch] / 255.0 - cmean);
    }
  return x;
}

// The random C = 2 model (write_random_model) in `dir`, as float or as int8. The int8 one is calibrated on
// three scenes by `grconv quantize`; a failure to quantize fails the calling test.
inline std::string write_test_model(const std::string& dir, ModelKind kind, uint32_t seed = 21) {
  const std::string float_path = write_random_model(dir + "/random_c2.grcv", 2, seed);
  if (kind == ModelKind::float32) return float_path;
  const std::string calib = dir + "/calib", int8_path = dir + "/random_c2_int8.grcv";
  std::filesystem::create_directories(calib);
  for (uint32_t i = 0; i < 3; ++i)
    write_npy_f32(calib + "/x" + std::to_string(i) + ".npy", scene_network_input(900 + i), 4, 224, 224);
  std::string log;
  const int code = run_program(
      {program("grconv"), "quantize", "--model", float_path, "--calib", calib, "--out", int8_path}, dir, &log);
  EXPECT_EQ(code, 0) << "grconv quantize: " << log;
  return int8_path;
}

}  // namespace grconv::testing
