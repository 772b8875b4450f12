#include "drivers/dds/dds.hpp"

#include <cstdlib>
#include <memory>
#include <thread>

#include "drivers/clock/clock.hpp"
#include "model/base/error.hpp"
#include "model/base/paths.hpp"

namespace grconv::dds {

int32_t check(int32_t rc, const std::string& what) {
  if (rc < 0) throw Error(what + ": " + dds_strretcode(rc));
  return rc;
}

void throw_dds_error(int32_t rc, const char* call, const std::string& topic) {
  throw Error(std::string(call) + "(" + topic + "): " + dds_strretcode(rc));
}

std::string ensure_dds_config() {
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri && *uri) return uri;
  const std::string uri = "file://" + loopback_dds_config();
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 0);
  return std::getenv("CYCLONEDDS_URI");
}

uint32_t default_domain() {
  const char* env = std::getenv("GRCONV_DDS_DOMAIN");
  if (!env || !*env) return DDS_DOMAIN_DEFAULT;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  // Cyclone's default port mapping leaves room for domains 0..232.
  if (*end != '\0' || v < 0 || v > 232)
    throw Error(std::string("GRCONV_DDS_DOMAIN=") + env + ": not a domain id in 0..232");
  return static_cast<uint32_t>(v);
}

int64_t wall_time_ns() { return clock::wall_ns(); }
int64_t monotonic_ns() { return clock::monotonic_ns(); }

void Entity::reset() {
  // Already deleted with its parent is fine: Cyclone answers BAD_PARAMETER / ALREADY_DELETED.
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

Participant::Participant(uint32_t domain) : domain_(domain) {
  const std::string uri = ensure_dds_config();
  const dds_entity_t p = dds_create_participant(domain, nullptr, nullptr);
  if (p < 0)
    throw Error("dds_create_participant(domain " + std::to_string(domain) + "): " + dds_strretcode(p) +
                " (configuration CYCLONEDDS_URI=" + uri + ")");
  entity_ = Entity(p);
}

namespace {

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

QosPtr make_qos(const QosSpec& spec) {
  QosPtr qos(dds_create_qos());
  if (!qos) throw Error("dds_create_qos: out of memory");
  dds_qset_reliability(qos.get(),
                       spec.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                                 : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(qos.get(), spec.durability == Durability::transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                                : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, spec.depth);
  return qos;
}

Entity create_topic(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& name) {
  if (!descriptor) throw Error("topic " + name + ": no type descriptor");
  const dds_entity_t t = dds_create_topic(participant.get(), descriptor, name.c_str(), nullptr, nullptr);
  check(t, "dds_create_topic(" + name + ", " + descriptor->m_typename + ")");
  return Entity(t);
}

template <class StatusFn>
bool wait_for_count(StatusFn current, uint32_t count, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (current() >= count) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace

RawWriter::RawWriter(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& topic,
                     const QosSpec& qos)
    : topic_name_(topic), topic_(create_topic(participant, descriptor, topic)) {
  const QosPtr q = make_qos(qos);
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(kWriterLivelinessLease.count()));
  const dds_entity_t w = dds_create_writer(participant.get(), topic_.get(), q.get(), nullptr);
  check(w, "dds_create_writer(" + topic + ")");
  writer_ = Entity(w);
}

void RawWriter::write(const void* sample) { check(dds_write(writer_.get(), sample), "dds_write", topic_name_); }

void RawWriter::write(const void* sample, int64_t source_timestamp_ns) {
  check(dds_write_ts(writer_.get(), sample, source_timestamp_ns), "dds_write_ts", topic_name_);
}

uint32_t RawWriter::matched_readers() const {
  dds_publication_matched_status_t status{};
  check(dds_get_publication_matched_status(writer_.get(), &status),
        "dds_get_publication_matched_status(" + topic_name_ + ")");
  return status.current_count;
}

bool RawWriter::wait_for_readers(uint32_t count, std::chrono::milliseconds timeout) const {
  return wait_for_count([this] { return matched_readers(); }, count, timeout);
}

bool RawWriter::wait_for_acks(std::chrono::milliseconds timeout) const {
  const dds_return_t rc = dds_wait_for_acks(writer_.get(), DDS_MSECS(timeout.count()));
  if (rc == DDS_RETCODE_TIMEOUT) return false;
  check(rc, "dds_wait_for_acks(" + topic_name_ + ")");
  return true;
}

RawReader::RawReader(const Participant& participant, const dds_topic_descriptor_t* descriptor, const std::string& topic,
                     const QosSpec& qos)
    : topic_name_(topic), topic_(create_topic(participant, descriptor, topic)) {
  const QosPtr q = make_qos(qos);
  const dds_entity_t r = dds_create_reader(participant.get(), topic_.get(), q.get(), nullptr);
  check(r, "dds_create_reader(" + topic + ")");
  reader_ = Entity(r);
  const dds_entity_t c = dds_create_readcondition(reader_.get(), DDS_ANY_STATE);
  check(c, "dds_create_readcondition(" + topic + ")");
  condition_ = Entity(c);
  const dds_entity_t ws = dds_create_waitset(participant.get());
  check(ws, "dds_create_waitset(" + topic + ")");
  waitset_ = Entity(ws);
  check(dds_waitset_attach(waitset_.get(), condition_.get(), 0), "dds_waitset_attach(" + topic + ")");
}

bool RawReader::wait(std::chrono::nanoseconds timeout) {
  const int32_t n = check(dds_waitset_wait(waitset_.get(), nullptr, 0, timeout.count()), "dds_waitset_wait",
                          topic_name_);
  return n > 0;
}

bool RawReader::take_into(void* sample, SampleInfo* info) {
  for (;;) {
    void* buffer[1] = {sample};
    dds_sample_info_t si[1];
    const int32_t n = check(dds_take(reader_.get(), buffer, si, 1, 1), "dds_take", topic_name_);
    if (n == 0) return false;
    if (!si[0].valid_data) continue;  // a dispose / no-writers notification
    if (info) *info = SampleInfo{si[0].source_timestamp, wall_time_ns(), monotonic_ns(), si[0].publication_handle};
    return true;
  }
}

uint32_t RawReader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  check(dds_get_subscription_matched_status(reader_.get(), &status),
        "dds_get_subscription_matched_status(" + topic_name_ + ")");
  return status.current_count;
}

bool RawReader::wait_for_writers(uint32_t count, std::chrono::milliseconds timeout) const {
  return wait_for_count([this] { return matched_writers(); }, count, timeout);
}

}  // namespace grconv::dds
