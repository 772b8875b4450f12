#pragma once
// Our DDS types as Cyclone sees them on the wire: the serialized-type object (ddsi_sertype) Cyclone builds
// from each generated descriptor, taken from a real topic, and the serialized payload of a sample (what a
// DATA submessage carries: the 4-byte CDR encapsulation header, then the CDR). Shared by fuzz_dds_wire (which
// feeds arbitrary payloads to Cyclone's receive path) and make_fuzz_corpus (which writes its seeds).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include "drivers/dds/domain_lease.hpp"
#include "drivers/dds/messages.hpp"
#include "model/base/error.hpp"

namespace grconv::fuzz {

// One writer and one reader of Msg in the same participant (local delivery: no network traffic needed).
template <class Msg>
class WireEndpoint {
 public:
  explicit WireEndpoint(const dds::Participant& p)
      : topic_name_(topic_for(msg::Traits<Msg>::descriptor()->m_typename)), writer_(p, topic_name_, dds::QosSpec{}) {
    const dds_entity_t topic = dds::check(dds_create_topic(p.get(), msg::Traits<Msg>::descriptor(), topic_name_.c_str(),
                                                           nullptr, nullptr),
                                          "dds_create_topic(" + topic_name_ + ")");
    reader_ = dds::Entity(dds::check(dds_create_reader(p.get(), topic, nullptr, nullptr), "dds_create_reader"));
    if (!writer_.wait_for_readers(1, std::chrono::seconds(10))) throw Error(topic_name_ + ": reader never matched");
    const std::vector<uint8_t> first = serialize(Msg{});  // also yields the sertype
    (void)first;
  }
  WireEndpoint(const WireEndpoint&) = delete;
  WireEndpoint& operator=(const WireEndpoint&) = delete;

  // Writes m through our writer (encode + Cyclone's serializer) and returns the payload a peer would receive.
  std::vector<uint8_t> serialize(const Msg& m) {
    writer_.write(m);
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info;
    if (dds::check(dds_takecdr(reader_.get(), &sd, 1, &info, 0), "dds_takecdr") != 1 || !sd)
      throw Error(topic_name_ + ": the written sample did not arrive");
    if (!sertype_) sertype_ = ddsi_sertype_ref(sd->type);
    std::vector<uint8_t> bytes(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(sd);
    return bytes;
  }
  const ddsi_sertype* sertype() const { return sertype_; }

 private:
  static std::string topic_for(std::string type) {  // a topic name has no ':'
    std::replace(type.begin(), type.end(), ':', '_');
    return "grconv_fuzz/" + type;
  }

  std::string topic_name_;
  dds::Writer<Msg> writer_;
  dds::Entity reader_;
  const ddsi_sertype* sertype_ = nullptr;  // kept for the process's life
};

// Every message type, on a DDS domain of its own (a lease: fuzzers side by side never discover each other).
class WireTypes {
 public:
  WireTypes() = default;
  template <class Msg>
  WireEndpoint<Msg>& get() {
    return std::get<WireEndpoint<Msg>>(endpoints_);
  }

 private:
  dds::DomainLease lease_;
  dds::Participant participant_{lease_.id()};
  std::tuple<WireEndpoint<msg::GraspArray>, WireEndpoint<msg::EdgeStatus>, WireEndpoint<msg::JointCommand>,
             WireEndpoint<msg::JointState>, WireEndpoint<msg::GripperCommand>, WireEndpoint<msg::GripperState>>
      endpoints_{participant_, participant_, participant_, participant_, participant_, participant_};
};

}  // namespace grconv::fuzz
