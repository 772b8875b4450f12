#pragma once
// A small RAII layer over the Cyclone DDS C API: participant, topics, writers and readers of the
// idlc-generated types. Every return code is checked; a failure throws grconv::Error naming the call and
// dds_strretcode's text. Deleting the participant tears its children down (Cyclone's rule), so entities
// may be destroyed in any order.
#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>

namespace grconv::dds {

// rc < 0 → grconv::Error("<what>: <dds_strretcode(rc)>"); otherwise returns rc.
int32_t check(int32_t rc, const std::string& what);

// The same for hot paths: "<call>(<topic>)" is only built when rc < 0, so a successful call allocates nothing.
[[noreturn]] void throw_dds_error(int32_t rc, const char* call, const std::string& topic);
inline int32_t check(int32_t rc, const char* call, const std::string& topic) {
  if (rc < 0) throw_dds_error(rc, call, topic);
  return rc;
}

// Sets CYCLONEDDS_URI to the bundled loopback configuration (drivers/dds/loopback.xml) unless the user
// already set it, and returns the value in effect. Participant calls it, so no program of ours ever
// starts Cyclone with its default (multicast on every interface) configuration.
std::string ensure_dds_config();

// The domain programs join: $GRCONV_DDS_DOMAIN when set (tests give each process its own), else the
// configuration's default.
uint32_t default_domain();

// Wall-clock time as DDS stamps it (CLOCK_REALTIME, ns) and a monotonic clock for latencies.
int64_t wall_time_ns();
int64_t monotonic_ns();

enum class Reliability { best_effort, reliable };
enum class Durability { volatile_, transient_local };

struct QosSpec {
  Reliability reliability = Reliability::reliable;
  Durability durability = Durability::volatile_;
  int32_t depth = 1;  // keep-last depth
};

// A move-only owned entity handle.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { reset(); }

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void reset();

 private:
  dds_entity_t handle_ = 0;
};

class Participant {
 public:
  explicit Participant(uint32_t domain = default_domain());
  dds_entity_t get() const { return entity_.get(); }
  uint32_t domain() const { return domain_; }

 private:
  Entity entity_;
  uint32_t domain_;
};

struct SampleInfo {
  int64_t source_timestamp_ns = 0;  // the writer's clock (CLOCK_REALTIME) at write
  int64_t reception_ns = 0;         // this process's CLOCK_REALTIME when taken
  int64_t received_mono_ns = 0;     // this process's CLOCK_MONOTONIC when taken: what ages are measured from
  uint64_t publication_handle = 0;  // tells writers apart
};

// Every writer of ours offers automatic liveliness with this lease: a reader learns that a killed publisher is
// gone within about this time (dds::WriterLock), instead of at its participant's lease (Cyclone: 10 s). Readers
// keep the default (infinite) request, so writers without a lease still match.
inline constexpr std::chrono::milliseconds kWriterLivelinessLease{1000};

// Untyped writer/reader over a generated topic descriptor; the typed templates in messages.hpp wrap them.
class RawWriter {
 public:
  RawWriter(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& topic,
            const QosSpec& qos);
  void write(const void* sample);
  void write(const void* sample, int64_t source_timestamp_ns);
  uint32_t matched_readers() const;
  // Waits until at least `count` readers matched; false on timeout.
  bool wait_for_readers(uint32_t count, std::chrono::milliseconds timeout) const;
  // Reliable writers: waits until every matched reader acknowledged everything written; false on timeout.
  bool wait_for_acks(std::chrono::milliseconds timeout) const;
  const std::string& topic() const { return topic_name_; }

 private:
  std::string topic_name_;
  Entity topic_, writer_;
};

class RawReader {
 public:
  RawReader(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& topic,
            const QosSpec& qos);
  // Blocks until data is available or the timeout passes; true when data is available.
  bool wait(std::chrono::nanoseconds timeout);
  // Takes one sample into a loan; the callback sees it while the loan is held. Returns false when no
  // sample was available. Invalid samples (dispose / no-writers notifications) are consumed and skipped.
  // Allocates nothing itself (the control loop takes every period); Cyclone reuses the reader's loan.
  template <class F>
  bool take_one(F&& on_sample) {
    void* buffer[1] = {nullptr};
    dds_sample_info_t info[1];
    for (;;) {
      const int32_t n = check(dds_take(reader_.get(), buffer, info, 1, 1), "dds_take", topic_name_);
      if (n == 0) return false;
      const bool valid = info[0].valid_data;
      if (valid) {
        SampleInfo si{info[0].source_timestamp, wall_time_ns(), monotonic_ns(), info[0].publication_handle};
        struct LoanGuard {
          dds_entity_t reader;
          void** buffer;
          ~LoanGuard() { dds_return_loan(reader, buffer, 1); }
        } guard{reader_.get(), buffer};
        on_sample(buffer[0], si);
        return true;
      }
      check(dds_return_loan(reader_.get(), buffer, n), "dds_return_loan", topic_name_);
      buffer[0] = nullptr;
    }
  }
  // Takes one sample into the caller's own sample (no loan): Cyclone deserialises into it and reuses its
  // strings' and sequences' buffers when they are large enough, so a stream of same-sized samples (images)
  // allocates nothing. False when no valid sample was available.
  bool take_into(void* sample, SampleInfo* info = nullptr);
  // The "any sample" read condition, for a waitset of the caller's that waits on several readers at once.
  dds_entity_t read_condition() const { return condition_.get(); }
  uint32_t matched_writers() const;
  bool wait_for_writers(uint32_t count, std::chrono::milliseconds timeout) const;
  const std::string& topic() const { return topic_name_; }
  dds_entity_t entity() const { return reader_.get(); }  // for status queries and listeners (dds::WriterLock)

 private:
  std::string topic_name_;
  Entity topic_, reader_, condition_, waitset_;
};

}  // namespace grconv::dds
