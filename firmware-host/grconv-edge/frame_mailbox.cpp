#include "grconv-edge/frame_mailbox.hpp"

#include <utility>

namespace grconv::edge {

void FrameMailbox::publish() {
  {
    std::lock_guard lock(mutex_);
    std::swap(back_, middle_);
    if (fresh_) ++dropped_;  // the worker never saw the frame we just replaced
    fresh_ = true;
    ++published_;
  }
  cv_.notify_one();
}

camera::Frame* FrameMailbox::take() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return fresh_ || closed_; });
  if (!fresh_ || (closed_ && !drain_)) return nullptr;
  std::swap(middle_, front_);
  fresh_ = false;
  return &frames_[front_];
}

void FrameMailbox::close(bool drain) {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    drain_ = drain_ && drain;
  }
  cv_.notify_all();
}

uint64_t FrameMailbox::published() const {
  std::lock_guard lock(mutex_);
  return published_;
}

uint64_t FrameMailbox::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace grconv::edge
