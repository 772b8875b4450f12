#include "drivers/dds/writer_lock.hpp"

#include <algorithm>
#include <cstdio>

#include "drivers/dds/dds.hpp"

namespace grconv::dds {

WriterLock::WriterLock(dds_entity_t reader) : reader_(reader) {
  dds_listener_t* listener = dds_create_listener(this);
  if (!listener) throw_dds_error(DDS_RETCODE_OUT_OF_RESOURCES, "dds_create_listener", "writer lock");
  dds_lset_liveliness_changed(listener, &WriterLock::on_liveliness);
  const dds_return_t rc = dds_set_listener(reader_, listener);
  dds_delete_listener(listener);
  check(rc, "dds_set_listener", "writer lock");
}

// Cyclone waits for a listener call in progress before dds_set_listener returns: none runs on a dead object.
WriterLock::~WriterLock() { dds_set_listener(reader_, nullptr); }

void WriterLock::on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* self) {
  auto& lock = *static_cast<WriterLock*>(self);
  const uint64_t h = status.last_publication_handle;
  std::lock_guard guard(lock.mutex_);
  auto it = std::find(lock.not_alive_.begin(), lock.not_alive_.end(), h);
  if (status.not_alive_count_change > 0) {  // this writer's lease ran out
    if (it == lock.not_alive_.end()) {
      lock.not_alive_[lock.next_slot_] = h;
      lock.next_slot_ = (lock.next_slot_ + 1) % lock.not_alive_.size();
    }
  } else if (status.alive_count_change > 0 && it != lock.not_alive_.end()) {  // alive again
    *it = 0;
  }
}

bool WriterLock::gone(uint64_t handle) const {
  {
    std::lock_guard guard(mutex_);
    if (std::find(not_alive_.begin(), not_alive_.end(), handle) != not_alive_.end()) return true;
  }
  std::array<dds_instance_handle_t, 64> matched{};
  const dds_return_t n = dds_get_matched_publications(reader_, matched.data(), matched.size());
  if (n < 0) return false;                                    // cannot tell: the held writer stays held (the safe side)
  if (static_cast<size_t>(n) > matched.size()) return false;  // more writers than we list: cannot tell either
  return std::find(matched.begin(), matched.begin() + n, handle) == matched.begin() + n;
}

WriterLock::Verdict WriterLock::admit(uint64_t handle) {
  if (held_ == handle && handle != 0) return Verdict::same;
  if (held_ == 0) {
    held_ = handle;
    return Verdict::first;
  }
  if (gone(held_)) {
    held_ = handle;
    return Verdict::replaced;
  }
  return Verdict::other;
}

std::string WriterLock::describe(uint64_t handle) const {
  char buf[96];
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader_, handle);
  if (!e) {
    std::snprintf(buf, sizeof buf, "writer (handle 0x%llx, no longer matched)",
                  static_cast<unsigned long long>(handle));
    return buf;
  }
  std::string guid;
  for (size_t i = 0; i < sizeof e->key.v; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", e->key.v[i]);
    guid += buf;
    if (i == 3 || i == 7 || i == 11) guid += ':';
  }
  dds_builtintopic_free_endpoint(e);
  std::snprintf(buf, sizeof buf, " (handle 0x%llx)", static_cast<unsigned long long>(handle));
  return "writer " + guid + buf;
}

}  // namespace grconv::dds
