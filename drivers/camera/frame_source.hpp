#pragma once
// Where frames come from: dataset or file-sequence replay at a set rate, or a V4L2 camera (colour, and depth). A
// corrupt frame (unreadable image, wrong size, no valid depth) is logged, counted and skipped: next() moves on to the
// following frame.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "drivers/camera/frame.hpp"
#include "drivers/camera/pacer.hpp"

namespace grconv::camera {

using LogFn = std::function<void(const std::string&)>;
void log_to_stderr(const std::string& line);  // "grconv camera: <line>"

enum class CropMode {
  automatic,  // jacquard: the full (square) frame; everything else: the centre window
  centre,     // the 224 window in the middle (the reference CameraData crop)
  full,       // the whole frame, which must be square (resized by the preprocessor)
  dataset,    // cornell: centred on the ground-truth grasps as the dataset evaluation does; jacquard: full
};
CropMode parse_crop_mode(const std::string& text);  // throws grconv::Error

struct SourceOptions {
  double rate_hz = 10;       // frames per second (replay and synthetic; V4L2 asks the device for it)
  int64_t max_frames = -1;   // stop after this many good frames (-1: no limit)
  std::optional<bool> loop;  // replay: start over at the end (default: loop when max_frames is set)
  CropMode crop = CropMode::automatic;
  int crop_size = 224;
  std::string intrinsics_path;         // calib intrinsics JSON; otherwise the folder's intrinsics.json / camera.json
  double depth_scale = 0.001;          // metres per unit of 16-bit depth images (and of a V4L2 Z16 depth node)
  std::string depth_calibration_path;  // v4l2:COLOUR+DEPTH: intrinsics of both and depth→colour extrinsics
  int dds_domain = -1;                 // ros2: the DDS domain of the camera's topics (-1: dds::default_domain())
  LogFn log = log_to_stderr;
};

class FrameSource {
 public:
  explicit FrameSource(const SourceOptions& options);
  virtual ~FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  virtual std::string describe() const = 0;
  // Blocks until the next good frame is due and fills `frame` (its buffers are reused where the source can).
  // False at the end of the stream, after max_frames good frames, or once stop() was called.
  virtual bool next(Frame& frame) = 0;
  // Thread-safe: wakes a blocked next(), which then returns false.
  virtual void stop() { pacer_.interrupt(); }
  // False for colour-only cameras: their frames have an empty depth image.
  virtual bool has_depth() const { return true; }
  // True while the source has nothing to deliver (no frame yet; a live stream that stopped).
  virtual bool waiting() const { return delivered() == 0; }

  uint64_t delivered() const { return delivered_.load(); }
  uint64_t corrupt() const { return corrupt_.load(); }
  // Frames a live source received but could not use as a frame (unpaired, out of order).
  uint64_t dropped() const { return dropped_.load(); }
  // The last corrupt frame's reason for kCorruptReasonHoldNs after it, else the last problem of any kind.
  std::string last_problem() const;
  static constexpr int64_t kCorruptReasonHoldNs = 30'000'000'000;

 protected:
  // Logs "<what>: <why>" (throttled: log_problem), counts it; the frame number it held is not reused.
  void report_corrupt(const std::string& what, const std::string& why);
  // Stamps the capture time and sequence, counts the frame; false when max_frames is reached already.
  bool limit_reached() const { return options_.max_frames >= 0 && delivered() >= uint64_t(options_.max_frames); }
  void deliver(Frame& frame);
  // A live source's frame it received but cannot use: dropped (unpaired, out of order) or rejected (counted as
  // corrupt). `line` becomes the last problem; logged (throttled: log_problem) when `log`.
  void count_problem(bool dropped, const std::string& line, bool log);
  // A stream of bad frames is not a log flood: the first problem of each kind (its line without the digits) is
  // logged, then at most one line of that kind every kProblemLogIntervalNs, which says how many more there were.
  static constexpr int64_t kProblemLogIntervalNs = 5'000'000'000;
  void log_problem(const std::string& line);
  uint64_t take_sequence() { return next_sequence_++; }

  SourceOptions options_;
  Pacer pacer_;

 private:
  std::atomic<uint64_t> delivered_{0}, corrupt_{0}, dropped_{0};
  void note_problem(bool corrupt, const std::string& line);

  uint64_t next_sequence_ = 0;
  mutable std::mutex problem_mutex_;
  std::string last_problem_, last_corrupt_;
  int64_t last_corrupt_mono_ns_ = 0;
  struct ProblemKind {
    uint64_t key = 0;
    int64_t last_log_mono_ns = 0;
    uint64_t unlogged = 0;
  };
  ProblemKind kinds_[8];  // the kinds seen last; the least recently logged gives way to a new one
};

// Why the frame cannot be used ("" when it is fine): empty or mistyped images, rgb and depth of different
// sizes, a size other than the expected one (when given), no finite positive depth pixel at all (when
// depth is required), a frame smaller than the crop.
std::string frame_problem(const RgbdFrame& frame, int expected_width, int expected_height, bool need_depth,
                          int crop_size);

// The crop for a frame of this size under the mode (dataset mode falls back to centre when there is no
// dataset window). Throws grconv::Error when the frame cannot hold it.
CropWindow choose_crop(CropMode mode, bool jacquard, int height, int width, int crop_size,
                       const std::optional<CropWindow>& dataset_window);

// "cornell:DIR", "jacquard:DIR", "replay:DIR", "v4l2[:/dev/videoN[@WxH][+/dev/videoM[@WxH]]]" (colour, and a
// Z16 depth node aligned to it), and the kinds added with add_source_kind: "ros2:NAMESPACE"
// (drivers/camera/ros2), "ros1:NAMESPACE" (drivers/camera/ros1). (The synthetic scene generator is
// drivers/camera/synthetic, for tests and benchmarks: make_synthetic_source.)
std::unique_ptr<FrameSource> open_source(const std::string& spec, const SourceOptions& options);

// A source kind that lives in a target above this one (a transport's topics): open_source("KIND:ARG") calls
// the factory with ARG. The sources a program links add themselves at start-up
// (firmware-host/common/camera_sources.hpp), so a program built without a transport does not link it.
using SourceFactory = std::unique_ptr<FrameSource> (*)(const std::string& arg, const SourceOptions& options);
void add_source_kind(const std::string& kind, SourceFactory factory);

}  // namespace grconv::camera
