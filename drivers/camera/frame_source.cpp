#include "drivers/camera/frame_source.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "drivers/camera/file_replay.hpp"
#include "drivers/camera/v4l2_source.hpp"
#include "drivers/clock/clock.hpp"
#include "model/base/error.hpp"

namespace grconv::camera {

void log_to_stderr(const std::string& line) { std::fprintf(stderr, "grconv camera: %s\n", line.c_str()); }

CropMode parse_crop_mode(const std::string& text) {
  if (text == "auto") return CropMode::automatic;
  if (text == "centre" || text == "center") return CropMode::centre;
  if (text == "full") return CropMode::full;
  if (text == "dataset") return CropMode::dataset;
  throw Error("crop mode '" + text + "': expected auto, centre, full or dataset");
}

FrameSource::FrameSource(const SourceOptions& options) : options_(options), pacer_(options.rate_hz) {
  if (!options_.log) options_.log = log_to_stderr;
  if (options_.crop_size < 8) throw Error("crop size " + std::to_string(options_.crop_size) + ": too small");
  if (!(options_.depth_scale > 0)) throw Error("depth scale must be positive");
}

std::string FrameSource::last_problem() const {
  std::lock_guard lock(problem_mutex_);
  // A corrupt frame's reason outlives the routine drops after it (an unpaired partner) for a while, so that
  // status readers see why the corrupt count rose.
  if (!last_corrupt_.empty() && clock::monotonic_ns() - last_corrupt_mono_ns_ < kCorruptReasonHoldNs)
    return last_corrupt_;
  return last_problem_;
}

void FrameSource::note_problem(bool corrupt, const std::string& line) {
  std::lock_guard lock(problem_mutex_);
  last_problem_ = line;
  if (corrupt) {
    last_corrupt_ = line;
    last_corrupt_mono_ns_ = clock::monotonic_ns();
  }
}

void FrameSource::count_problem(bool dropped, const std::string& line, bool log) {
  (dropped ? dropped_ : corrupt_).fetch_add(1);
  note_problem(!dropped, line);
  if (log) log_problem(line);
}

void FrameSource::log_problem(const std::string& line) {
  uint64_t key = 1469598103934665603ull;  // FNV-1a of the line without its digits (stamps, sizes, numbers)
  for (const char c : line)
    if (c < '0' || c > '9') key = (key ^ uint8_t(c)) * 1099511628211ull;
  const int64_t now = clock::monotonic_ns();
  uint64_t held_back = 0;
  {
    std::lock_guard lock(problem_mutex_);
    ProblemKind* kind = nullptr;
    for (ProblemKind& k : kinds_)
      if (k.key == key) kind = &k;
    if (kind && now - kind->last_log_mono_ns < kProblemLogIntervalNs) {
      ++kind->unlogged;
      return;
    }
    if (!kind) {
      kind = &kinds_[0];
      for (ProblemKind& k : kinds_)
        if (k.last_log_mono_ns < kind->last_log_mono_ns) kind = &k;
      *kind = ProblemKind{key, 0, 0};
    }
    kind->last_log_mono_ns = now;
    held_back = kind->unlogged;
    kind->unlogged = 0;
  }
  if (held_back == 0) options_.log(line);
  else options_.log(line + " (and " + std::to_string(held_back) + " more like it since the last such line)");
}

void FrameSource::report_corrupt(const std::string& what, const std::string& why) {
  const uint64_t sequence = take_sequence();
  corrupt_.fetch_add(1);
  const std::string line = "frame " + std::to_string(sequence) + " (" + what + ") skipped: " + why;
  note_problem(true, line);
  log_problem(line);
}

void FrameSource::deliver(Frame& frame) {
  frame.sequence = take_sequence();
  frame.capture_wall_ns = clock::wall_ns();
  frame.capture_mono_ns = clock::monotonic_ns();
  delivered_.fetch_add(1);
}

std::string frame_problem(const RgbdFrame& frame, int expected_width, int expected_height, bool need_depth,
                          int crop_size) {
  const cv::Mat& rgb = frame.rgb;
  const cv::Mat& depth = frame.depth;
  if (rgb.empty()) return "no colour image";
  if (rgb.type() != CV_8UC3) return "colour image is not 8-bit, 3 channels";
  if (need_depth || !depth.empty()) {
    if (depth.empty()) return "no depth image";
    if (depth.type() != CV_32FC1) return "depth image is not float32 single channel";
    if (depth.size() != rgb.size())
      return "depth " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + " does not match colour " +
             std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows);
  }
  if (expected_width > 0 && (rgb.cols != expected_width || rgb.rows != expected_height))
    return "size " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) + ", expected " +
           std::to_string(expected_width) + "x" + std::to_string(expected_height);
  if (rgb.cols < crop_size || rgb.rows < crop_size)
    return "size " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) + " is smaller than the " +
           std::to_string(crop_size) + " px crop";
  if (!depth.empty()) {
    bool any_valid = false;
    for (int r = 0; r < depth.rows && !any_valid; ++r) {
      const float* row = depth.ptr<float>(r);
      for (int c = 0; c < depth.cols; ++c)
        if (std::isfinite(row[c]) && row[c] > 0) {
          any_valid = true;
          break;
        }
    }
    if (!any_valid) return "depth has no valid pixel (all NaN or zero)";
  }
  return "";
}

CropWindow choose_crop(CropMode mode, bool jacquard, int height, int width, int crop_size,
                       const std::optional<CropWindow>& dataset_window) {
  if (mode == CropMode::dataset && dataset_window) return *dataset_window;
  const bool full = mode == CropMode::full || (jacquard && (mode == CropMode::automatic || mode == CropMode::dataset));
  if (full) return full_frame(height, width);
  return centre_crop(height, width, crop_size);
}

namespace {

std::mutex added_kinds_mutex;
std::map<std::string, SourceFactory>& added_kinds() {
  static std::map<std::string, SourceFactory> kinds;
  return kinds;
}

SourceFactory added_kind(const std::string& kind) {
  std::lock_guard lock(added_kinds_mutex);
  const auto it = added_kinds().find(kind);
  return it == added_kinds().end() ? nullptr : it->second;
}

}  // namespace

void add_source_kind(const std::string& kind, SourceFactory factory) {
  std::lock_guard lock(added_kinds_mutex);
  added_kinds()[kind] = factory;
}

std::unique_ptr<FrameSource> open_source(const std::string& spec, const SourceOptions& options) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "cornell" || kind == "jacquard" || kind == "replay") {
    if (arg.empty()) throw Error("source '" + spec + "': needs a folder (" + kind + ":DIR)");
    const ReplayKind rk = kind == "cornell"    ? ReplayKind::cornell
                          : kind == "jacquard" ? ReplayKind::jacquard
                                               : ReplayKind::files;
    return std::make_unique<FileReplaySource>(rk, arg, options);
  }
  if (kind == "synthetic")  // the scene generator is an offline tool, not part of the edge node
    throw Error("source '" + spec +
                "': synthetic scenes are not a live source of the edge node; render them with "
                "`grconv synth --seed S --count N --out DIR` and replay them with --source cornell:DIR");
  if (const SourceFactory factory = added_kind(kind)) return factory(arg, options);
  if (kind == "v4l2") return std::make_unique<V4l2Source>(arg, options);  // "" is /dev/video0
  throw Error("source '" + spec +
              "': expected cornell:DIR, jacquard:DIR, replay:DIR, v4l2[:DEVICE[+DEPTH_DEVICE]], ros2:NAMESPACE or "
              "ros1:NAMESPACE "
              "(ros2/ros1 in programs built with DDS / roscpp)");
}

}  // namespace grconv::camera
