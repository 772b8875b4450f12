#include "grconv-edge/prepared_handoff.hpp"

namespace grconv::edge {

PreparedFrame* PreparedHandoff::acquire() {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (closed_) return nullptr;
    for (int i = 0; i < 2; ++i)
      if (state_[i] == State::free) {
        state_[i] = State::filling;
        return &slots_[i];
      }
    cv_.wait(lock);
  }
}

void PreparedHandoff::submit(PreparedFrame* slot) {
  {
    std::lock_guard lock(mutex_);
    const int i = index_of(slot);
    const int other = 1 - i;
    if (state_[other] == State::ready) {  // the network never took it and a newer one is here
      state_[other] = State::free;
      ++dropped_;
    }
    state_[i] = State::ready;
    submitted_[i] = ++submissions_;
  }
  cv_.notify_all();
}

PreparedFrame* PreparedHandoff::take() {
  std::unique_lock lock(mutex_);
  for (;;) {
    int newest = -1;
    for (int i = 0; i < 2; ++i)
      if (state_[i] == State::ready && (newest < 0 || submitted_[i] > submitted_[newest])) newest = i;
    if (closed_ && (!drain_ || newest < 0)) return nullptr;
    if (newest >= 0) {
      state_[newest] = State::busy;
      return &slots_[newest];
    }
    cv_.wait(lock);
  }
}

void PreparedHandoff::release(PreparedFrame* slot) {
  {
    std::lock_guard lock(mutex_);
    state_[index_of(slot)] = State::free;
  }
  cv_.notify_all();
}

void PreparedHandoff::close(bool drain) {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    drain_ = drain_ && drain;
  }
  cv_.notify_all();
}

uint64_t PreparedHandoff::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace grconv::edge
