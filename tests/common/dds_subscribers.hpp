#pragma once
// A test that starts a subscriber process (grconv-echo, a controller) before a publisher waits for the
// subscriber the way DDS tells it: a writer of the topic's type that writes nothing, whose publication matched
// status counts the readers that are up. Waiting on that event, not on a sleep, orders the processes.
// (C++17, for test_ros1 too: roscpp's headers.)
#include <chrono>
#include <cstdint>
#include <string>

#include "drivers/dds/dds.hpp"
#include "drivers/dds/messages.hpp"

namespace grconv::testing {

// Discovery takes tens of milliseconds on loopback; a loaded 2-core machine can take seconds.
inline constexpr std::chrono::seconds kDiscoveryTimeout{60};

// True once `count` readers of DDS topic `topic` (message type Msg: msg::GraspArray, msg::EdgeStatus, ...)
// match a writer of this process; false after `timeout`. The writer offers reliable, transient-local
// delivery, the most any reader of ours asks for, so it matches each of them whatever the topic's QoS.
template <class Msg>
bool wait_for_subscribers(const std::string& topic, uint32_t count,
                          std::chrono::milliseconds timeout = kDiscoveryTimeout) {
  const dds::Participant participant;  // the leased test domain (GRCONV_DDS_DOMAIN)
  const dds::QosSpec strongest{dds::Reliability::reliable, dds::Durability::transient_local, 1};
  const dds::Writer<Msg> probe(participant, topic, strongest);
  return probe.wait_for_readers(count, timeout);
}

}  // namespace grconv::testing
