#pragma once
// What a camera driver node publishes (sensor_msgs Image colour, Image depth aligned to colour, CameraInfo),
// turned into frames, whatever the transport (ROS 2 over DDS, ROS 1): decoding of the encodings we take,
// intrinsics from CameraInfo, and the pairing of colour with depth by stamp. Transports hand in views of their
// messages; nothing here allocates once the buffers of a frame size exist.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "calib/camera.hpp"
#include "drivers/camera/frame.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/views/image_views.hpp"

namespace grconv::camera {

// The default topics of realsense2_camera (and orbbec_camera) under a namespace: "<ns>/color/image_raw", ...
struct ImageTopics {
  std::string colour, depth, camera_info;
};
// "camera" → "/camera/color/image_raw", ...; "" → "/color/image_raw"; leading and trailing '/' are ignored.
ImageTopics default_image_topics(const std::string& ns);
// The argument of ros2:/ros1: specs: "camera,depth=/d" → the defaults under /camera with the depth topic
// replaced (keys color, depth, info). Throws grconv::Error.
ImageTopics parse_image_topics(const std::string& spec_arg);

// Why a camera's frame_id cannot name our grasps ("" when it can): more than kMaxFrameIdBytes bytes, or a byte
// that is not printable ASCII (a NUL, a control character, non-ASCII). An empty one is fine (the node's
// --frame-id then names the grasps).
std::string frame_id_problem(std::string_view frame_id);
// Why a header stamp cannot be used ("" when it can): before the epoch, or seconds beyond int32 (our messages'
// builtin_interfaces/Time; a ROS 1 uint32 stamp past 2038 is refused here, never wrapped).
std::string stamp_problem(int64_t stamp_ns);

// rgb8, bgr8, rgba8 → CV_8UC3 (R, G, B). Returns "" or why the image cannot be used.
std::string decode_colour_image(const ImageView& image, cv::Mat& rgb);
// 16UC1 (millimetres, 0 = no depth) or 32FC1 (metres; NaN, +Inf too far and -Inf too close per REP 117, and
// 0 are no depth, and all become 0) → CV_32FC1 metres. Returns "" or why not.
std::string decode_depth_image(const ImageView& image, cv::Mat& depth);
// K and D (plumb_bob; rational_polynomial or equidistant only without their extra terms; none) → intrinsics.
// Returns "" or why not (binning or a region of interest, which the K of the full sensor does not describe).
std::string intrinsics_from_camera_info(const CameraInfoView& info, calib::CameraIntrinsics& out);

// Pairs colour with depth: a colour and a depth frame pair when their stamps are within half a frame period
// (the period: the smallest gap between the last colour stamps, else 1 / rate_hz). A frame that can no longer
// pair (its partner came and went) is dropped as unpaired; one not newer than the last of its stream or than
// the last pair as out of order. Every drop and rejection is counted; none reaches a frame.
//
// The camera's clock against ours: each frame's offset is its stamp less the receiver's clock at its arrival.
// A frame whose offset differs from that of the last frame taken by more than kClockJumpNs is refused as a
// clock jump (a driver restarted on its device clock, one future stamp). The pairing resynchronises — forgets
// its stamps and period and starts a new timeline with the frame — on the kResyncAfter-th consecutive frame
// that jumped to the same offset (within kClockJumpNs) or that was out of order: a single bad stamp costs that
// frame only, a clock that really moved costs kResyncAfter - 1 frames.
class RgbdPairer {
 public:
  static constexpr int64_t kClockJumpNs = 5'000'000'000;
  static constexpr int kResyncAfter = 3;
  struct Counts {
    uint64_t unpaired = 0, out_of_order = 0, rejected = 0;
  };
  RgbdPairer(double rate_hz, CropMode crop, int crop_size);

  void on_camera_info(const CameraInfoView& info);
  void on_colour(const ImageView& image);
  void on_depth(const ImageView& image);
  // Moves the pair, once there is one, into `frame` (images swapped with the frame's, so buffers circulate):
  // images, intrinsics, crop, frame_id and stamp (capture_wall_ns). False when no pair is ready.
  bool take_pair(Frame& frame);
  // While a pair is ready, feed no more frames: take it first.
  bool pair_ready() const { return pair_ready_; }

  const Counts& counts() const { return counts_; }
  uint64_t dropped() const { return counts_.unpaired + counts_.out_of_order; }
  // The last drop or rejection, "<stream> <stamp>: <why>" ("" when none); changes with every one.
  const std::string& last_problem() const { return last_problem_; }
  uint64_t problems() const { return counts_.unpaired + counts_.out_of_order + counts_.rejected; }
  uint64_t resyncs() const { return resyncs_; }
  int64_t tolerance_ns() const;
  int64_t period_ns() const;

 private:
  struct Pending {
    cv::Mat image;
    int64_t stamp_ns = 0;
    std::string frame_id;
    bool present = false;
  };
  void problem(const char* stream, int64_t stamp_ns, std::string_view why);
  void drop_unpaired(const char* stream, Pending& p, std::string_view why);
  void try_pair();
  void note_colour_stamp(int64_t stamp_ns);
  // The stamp checks every frame passes first (range, frame id, clock jump, order); false when it was refused
  // or dropped (counted, with the reason).
  bool admit(const char* stream, const ImageView& image, int64_t last_stream_ns);
  void resynchronise();

  double rate_hz_;
  CropMode crop_;
  int crop_size_;
  Pending colour_, depth_;
  cv::Mat colour_scratch_, depth_scratch_;  // decode targets that become the pending image when the frame is good
  int64_t last_colour_ns_ = INT64_MIN, last_depth_ns_ = INT64_MIN, last_pair_ns_ = INT64_MIN;
  static constexpr int kPeriodWindow = 8;
  int64_t gaps_[kPeriodWindow] = {};
  int gap_count_ = 0, gap_next_ = 0;
  bool pair_ready_ = false;
  int width_ = 0, height_ = 0;  // of the stream, from the first pair
  calib::CameraIntrinsics intrinsics_;
  bool have_intrinsics_ = false;
  std::string intrinsics_problem_ = "no camera_info received yet";
  Counts counts_;
  std::string last_problem_;
  bool have_offset_ = false;
  int64_t offset_ns_ = 0;       // stamp − receiver clock of the last frame taken
  int64_t jump_offset_ns_ = 0;  // the offset the consecutive jumped frames agree on
  int jumps_ = 0, out_of_order_run_ = 0;
  uint64_t resyncs_ = 0;
};

}  // namespace grconv::camera
