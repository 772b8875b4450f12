#pragma once
// The camera of a cell calibration: a frame source of the edge node's (open_source: ros2:NS, ros1:NS, v4l2:..., a
// folder) read on a thread of its own, so the control loop keeps its rate while frames arrive and boards are
// detected. The loop asks for a station's frame with a time before which frames do not count (they may have been
// exposed while the arm still moved); the first frame received after it is searched for the board (chessboard,
// sub-pixel corners) and the result posted.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "calib/intrinsics.hpp"
#include "drivers/camera/frame_source.hpp"

namespace grconv::cell {

struct StationFrame {
  int station = -1;
  bool found = false;                  // the whole board was found
  std::vector<cv::Point2f> corners;    // sub-pixel
  calib::CameraIntrinsics intrinsics;  // the frame's (CameraInfo for ROS sources)
  int64_t received_mono_ns = 0;
};

class StationCamera {
 public:
  StationCamera(std::unique_ptr<camera::FrameSource> source, const calib::Chessboard& board);
  ~StationCamera();
  StationCamera(const StationCamera&) = delete;
  StationCamera& operator=(const StationCamera&) = delete;

  std::string describe() const { return description_; }
  // Waits up to timeout_s for the first frame; its intrinsics (false when none came).
  bool wait_first_frame(double timeout_s, calib::CameraIntrinsics& intrinsics);
  // Replaces any pending request.
  void request(int station, int64_t not_before_mono_ns);
  void cancel();
  std::optional<StationFrame> take();
  uint64_t frames() const;
  bool ended() const;

 private:
  void run();

  std::unique_ptr<camera::FrameSource> source_;
  calib::Chessboard board_;
  std::string description_;
  mutable std::mutex mutex_;
  std::condition_variable first_frame_;
  bool have_first_ = false, ended_ = false, stop_ = false;
  calib::CameraIntrinsics first_intrinsics_;
  int requested_ = -1;
  int64_t not_before_ns_ = 0;
  std::optional<StationFrame> result_;
  uint64_t frames_ = 0;
  std::thread thread_;
};

}  // namespace grconv::cell
