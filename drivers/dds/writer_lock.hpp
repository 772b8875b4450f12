#pragma once
// One source per input: a reader's samples are used from one writer (its publication handle), chosen by the first
// sample and then held. A sample from another writer is used only once the held one is gone — unmatched (deleted,
// or its participant's lease expired) or its liveliness lost — so a restarted publisher is taken as the new
// source, and two live publishers on one topic (a stray bridge, a `ros2 bag play`, a second simulator) are told
// apart from it. Our own writers offer automatic liveliness with a 1 s lease (dds::kWriterLivelinessLease), so a
// killed one is gone within about a second; a writer without a lease (another vendor's default) is gone when its
// participant's lease (Cyclone: 10 s) expires.
//
// Liveliness comes from a listener on the reader (Cyclone's thread); admit() runs in the caller's thread, allocates
// nothing, and asks Cyclone for the matched writers only when a sample from another writer arrives.
#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <mutex>
#include <string>

namespace grconv::dds {

class WriterLock {
 public:
  enum class Verdict {
    first,     // no writer held yet: this one is now
    same,      // the held writer
    replaced,  // the held writer is gone: this one is now held
    other,     // another writer while the held one lives: do not use the sample
  };

  // Installs a liveliness listener on `reader` (which must outlive this object and have no listener of its own).
  explicit WriterLock(dds_entity_t reader);
  ~WriterLock();
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

  Verdict admit(uint64_t publication_handle);
  uint64_t held() const { return held_; }  // 0 before the first sample
  void release() { held_ = 0; }            // forget the held writer (the next sample's is taken)
  // "writer 0123abcd… (handle 0x…)": the writer's GUID as Cyclone knows it, for logs. Allocates.
  std::string describe(uint64_t publication_handle) const;

 private:
  bool gone(uint64_t publication_handle) const;
  static void on_liveliness(dds_entity_t reader, const dds_liveliness_changed_status_t status, void* self);

  dds_entity_t reader_;
  uint64_t held_ = 0;
  // Writers whose liveliness Cyclone reported lost and not regained since (a few at most; the oldest is
  // overwritten when more are lost at once).
  mutable std::mutex mutex_;
  std::array<uint64_t, 16> not_alive_{};
  size_t next_slot_ = 0;
};

}  // namespace grconv::dds
