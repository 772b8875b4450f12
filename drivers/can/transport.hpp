#pragma once
// The seam between CANopen and the wire: send one `struct can_frame`, receive one with a timeout, and expose a
// pollable fd. SocketCanTransport (PF_CAN raw sockets) and SeqpacketTransport (AF_UNIX SOCK_SEQPACKET carrying
// the same 16-byte frames) implement it, so the protocol code never knows which bus it is on.
#include <chrono>
#include <span>
#include <string>

#include "drivers/can/frame.hpp"

namespace grconv::can {

struct RxInfo {
  std::chrono::nanoseconds timestamp{0};  // kernel receive time (CLOCK_REALTIME, SO_TIMESTAMPNS); 0 if none came
};

// When a frame reached the socket, on the steady clock: now minus the age its kernel timestamp gives (now when
// it has none or the realtime clock jumped). Timing decisions use this, so a late wake-up of the receiving
// thread is not mistaken for a late frame.
inline std::chrono::steady_clock::time_point steady_arrival(const RxInfo& info) {
  const auto now = std::chrono::steady_clock::now();
  if (info.timestamp.count() <= 0) return now;
  const auto age = std::chrono::system_clock::now().time_since_epoch() - info.timestamp;
  if (age <= std::chrono::nanoseconds(0) || age > std::chrono::seconds(10)) return now;
  return now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(age);
}

// Counts kept by a transport, readable at any time from the thread that uses it.
struct TransportStats {
  unsigned long frames_sent = 0;
  unsigned long frames_received = 0;
  unsigned long frames_filtered = 0;  // dropped by the receive filters (software filtering only)
  unsigned long error_frames = 0;     // error frames seen (bus-off and error-passive also raise CanError)
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;

  // Sends one whole frame or throws CanError: short_write, peer_closed, io, timeout (TX queue full for `timeout`).
  virtual void send(const ::can_frame& frame, std::chrono::milliseconds timeout = std::chrono::milliseconds(20)) = 0;

  // Waits up to `timeout` for one data frame that passes the filters. Returns false on timeout. Error frames
  // are decoded: bus-off throws CanError(bus_off), error-passive throws CanError(error_passive), other error
  // classes are counted and skipped. A frame of the wrong size throws malformed_frame; a closed peer, peer_closed.
  virtual bool receive(::can_frame& frame, std::chrono::nanoseconds timeout, RxInfo* info = nullptr) = 0;

  // Replaces the receive filters (an empty list receives nothing; default: everything).
  virtual void set_filters(std::span<const ::can_filter> filters) = 0;

  // Readable when a frame may be waiting (for the caller's own poll/epoll loop).
  virtual int poll_fd() const = 0;

  virtual const std::string& name() const = 0;
  virtual const TransportStats& stats() const = 0;
};

}  // namespace grconv::can
