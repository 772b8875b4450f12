#include "grconv-calibrate-cell/station_camera.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>

#include "drivers/clock/clock.hpp"

namespace grconv::cell {

StationCamera::StationCamera(std::unique_ptr<camera::FrameSource> source, const calib::Chessboard& board)
    : source_(std::move(source)), board_(board), description_(source_->describe()) {
  thread_ = std::thread([this] { run(); });
}

StationCamera::~StationCamera() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  source_->stop();
  thread_.join();
}

bool StationCamera::wait_first_frame(double timeout_s, calib::CameraIntrinsics& intrinsics) {
  std::unique_lock lock(mutex_);
  first_frame_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return have_first_ || ended_; });
  if (!have_first_) return false;
  intrinsics = first_intrinsics_;
  return true;
}

void StationCamera::request(int station, int64_t not_before_mono_ns) {
  std::lock_guard lock(mutex_);
  requested_ = station;
  not_before_ns_ = not_before_mono_ns;
  result_.reset();
}

void StationCamera::cancel() {
  std::lock_guard lock(mutex_);
  requested_ = -1;
  result_.reset();
}

std::optional<StationFrame> StationCamera::take() {
  std::lock_guard lock(mutex_);
  std::optional<StationFrame> r;
  r.swap(result_);
  return r;
}

uint64_t StationCamera::frames() const {
  std::lock_guard lock(mutex_);
  return frames_;
}

bool StationCamera::ended() const {
  std::lock_guard lock(mutex_);
  return ended_;
}

void StationCamera::run() {
  camera::Frame frame;
  cv::Mat grey;
  for (;;) {
    if (!source_->next(frame)) break;
    const int64_t received = clock::monotonic_ns();  // our clock: when the frame reached us
    int station = -1;
    {
      std::lock_guard lock(mutex_);
      if (stop_) break;
      ++frames_;
      if (!have_first_) {
        have_first_ = true;
        first_intrinsics_ = frame.intrinsics;
        first_frame_.notify_all();
      }
      if (requested_ >= 0 && received >= not_before_ns_) station = requested_;
    }
    if (station < 0) continue;
    cv::cvtColor(frame.image.rgb, grey, cv::COLOR_RGB2GRAY);
    StationFrame r;
    r.station = station;
    r.intrinsics = frame.intrinsics;
    r.received_mono_ns = received;
    if (auto corners = calib::detect_chessboard(grey, board_)) {
      r.found = true;
      r.corners = std::move(*corners);
    }
    std::lock_guard lock(mutex_);
    if (requested_ == station) {  // not cancelled or replaced meanwhile
      result_ = std::move(r);
      requested_ = -1;
    }
  }
  std::lock_guard lock(mutex_);
  ended_ = true;
  first_frame_.notify_all();
}

}  // namespace grconv::cell
