#pragma once
// Helpers for the edge tests: the loopback DDS set-up every test uses, frame fixtures on disk, small random
// models, and child processes (grconv-edge, grconv-echo, grconv) with captured output.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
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
#include "common/loopback_dds.hpp"
#include "common/shared_data.hpp"
#include "drivers/dds/domain_lease.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/runtime/graph/architecture.hpp"

extern char** environ;

namespace grconv::testing {

// Every test process: Cyclone on the project's loopback configuration, in a domain of its own.
class DdsTestEnvironment {
 public:
  DdsTestEnvironment() {
    use_loopback_dds();
    lease_ = std::make_unique<dds::DomainLease>();
  }
  uint32_t domain() const { return lease_->id(); }

 private:
  std::unique_ptr<dds::DomainLease> lease_;
};

inline DdsTestEnvironment& dds_env() {
  static DdsTestEnvironment env;
  return env;
}

inline std::string program(const std::string& name) { return std::string(GRCONV_BIN_DIR) + "/" + name; }

using Process = ChildProcess;

// Runs a program to completion; returns its exit status and fills `output` with stdout + stderr.
inline int run_program(const std::vector<std::string>& args, const std::string& scratch_dir, std::string* output = nullptr,
                       std::chrono::seconds timeout = std::chrono::seconds(120)) {
  static int counter = 0;
  const std::string base = scratch_dir + "/run" + std::to_string(counter++);
  Process p(args, base + ".out", base + ".err");
  const int code = p.wait(timeout);
  if (output) *output = p.out() + p.err();
  return code;
}

// One JSON object per line; a last line cut short (a subscriber killed mid-write) is ignored.
inline std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (in.eof() && text.back() != '\n') break;
    lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

// Polls until `done()` or the timeout; true when done.
template <class F>
bool eventually(F done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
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

}  // namespace grconv::testing
