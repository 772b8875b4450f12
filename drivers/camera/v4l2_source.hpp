#pragma once
// A V4L2 camera: a colour node (YUYV, MJPEG, RGB24 or BGR24, converted to RGB) and optionally the camera's
// separate depth node (Z16, a RealSense D4xx), each a V4l2Stream. Colour only: frames carry an empty depth image,
// for RGB-only models (n = 3). With depth: colour and depth pair by their buffers' capture stamps (within half a
// frame period; the older of an unpaired two is dropped and counted), and depth is aligned to colour with the
// user's calibration file (SourceOptions::depth_calibration_path). Frames flagged as errored by the driver, empty
// or short buffers, cut-short JPEGs and frames that fail to decode or decode to another size (v4l2_colour.hpp)
// are counted as corrupt and skipped, their buffers handed back to the driver. Built on every Linux system (the kernel
// header is always there); opening fails with a clear message naming the device when it does not exist.
#include <cstdint>
#include <memory>
#include <string>

#include "drivers/camera/depth_alignment.hpp"
#include "drivers/camera/frame_source.hpp"
#include "drivers/camera/v4l2_stream.hpp"

namespace grconv::camera {

class V4l2Source final : public FrameSource {
 public:
  // spec: "/dev/video0", "/dev/video0@1280x720", or "COLOUR[@WxH]+DEPTH[@WxH]" (parse_v4l2_source).
  V4l2Source(const std::string& spec, const SourceOptions& options);
  ~V4l2Source() override;

  std::string describe() const override;
  bool next(Frame& frame) override;
  bool has_depth() const override { return depth_ != nullptr; }

 private:
  // A frame of one stream held until its partner from the other stream comes.
  struct Pending {
    cv::Mat image;
    int64_t stamp_mono_ns = 0;  // the driver's capture stamp, else when it was dequeued
    bool driver_stamp = false;
    bool present = false;
  };
  // frame_problem for the stream (its size, depth when it has some) and the crop mode.
  std::string colour_frame_problem(const Frame& frame) const;
  // Dequeue what the stream has ready, converted, into its pending frame (a pending one it replaces is dropped).
  void take_colour();
  void take_depth();
  void count_drop(const std::string& line);  // logged, throttled (FrameSource::log_problem)
  void finish(Frame& frame, const Pending& colour);

  std::unique_ptr<V4l2Stream> colour_, depth_;
  calib::CameraIntrinsics intrinsics_;
  std::string intrinsics_origin_;
  DepthToColour calibration_;
  int64_t tolerance_ns_ = 0;
  Pending colour_pending_, depth_pending_;
  cv::Mat scratch_, depth_scratch_;  // conversion targets that become the pending image when the frame is good
  cv::Mat bgr_;                      // MJPEG decode scratch
};

}  // namespace grconv::camera
