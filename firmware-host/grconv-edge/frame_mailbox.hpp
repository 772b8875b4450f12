#pragma once
// Hands camera frames to the inference worker without ever queueing stale ones: a triple buffer where the
// producer fills one frame, the consumer works on another, and the third holds the newest finished frame.
// Publishing a frame while the previous newest is still untaken replaces it and counts a drop. Frames are
// swapped, never copied, so their image buffers are reused.
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "drivers/camera/frame.hpp"

namespace grconv::edge {

class FrameMailbox {
 public:
  // The producer's frame to fill (only the producer touches it until publish()).
  camera::Frame& back() { return frames_[back_]; }
  // The filled back() becomes the newest frame.
  void publish();
  // Waits for a frame newer than the last one taken; nullptr once closed (and, when draining, emptied).
  // The frame stays valid and untouched by the producer until the next take().
  camera::Frame* take();
  // No more frames. drain = true: take() still hands out the newest pending frame first.
  void close(bool drain);

  uint64_t published() const;
  uint64_t dropped() const;

 private:
  camera::Frame frames_[3];
  int back_ = 0, middle_ = 1, front_ = 2;
  bool fresh_ = false, closed_ = false, drain_ = true;
  uint64_t published_ = 0, dropped_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace grconv::edge
