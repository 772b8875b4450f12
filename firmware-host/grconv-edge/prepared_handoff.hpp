#pragma once
// Throughput mode's hand-off between the preprocess thread and the network thread: two prepared frames, one
// being filled while the network works on the other. The filler waits for a free slot, so at most one frame is
// preprocessed ahead of the network and none queues up; the network always takes the newest ready frame (an
// older ready one is dropped and counted). Frames move by swapping, so their buffers are reused.
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "grconv-edge/grasp_pipeline.hpp"

namespace grconv::edge {

class PreparedHandoff {
 public:
  // Filler: a free slot to fill, blocking while both are in use; nullptr once closed.
  PreparedFrame* acquire();
  // Filler: the slot is ready for the network.
  void submit(PreparedFrame* slot);
  // Network: the newest ready slot, blocking until there is one; nullptr once closed (and, when draining,
  // nothing is ready any more).
  PreparedFrame* take();
  // Either side: done with the slot (the network after publishing; the filler after a frame it rejected).
  void release(PreparedFrame* slot);
  // No more frames. drain = true: take() still hands out what is ready.
  void close(bool drain);

  uint64_t dropped() const;

 private:
  enum class State { free, filling, ready, busy };
  int index_of(const PreparedFrame* slot) const { return slot == &slots_[0] ? 0 : 1; }

  PreparedFrame slots_[2];
  State state_[2] = {State::free, State::free};
  uint64_t submitted_[2] = {0, 0};  // submission order: the newest ready slot wins
  uint64_t submissions_ = 0, dropped_ = 0;
  bool closed_ = false, drain_ = true;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
};

}  // namespace grconv::edge
