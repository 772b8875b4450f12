#pragma once
// Typed CAN errors: callers branch on kind() (bus-off → safe state, timeout → retry), the message says what and where.
#include <string>
#include <string_view>

#include "model/base/error.hpp"

namespace grconv::can {

enum class CanErrorKind {
  unsupported,        // the kernel has no CAN (socket(PF_CAN) → EAFNOSUPPORT) or the protocol is missing
  no_such_interface,  // if_nametoindex / SIOCGIFINDEX found no interface of that name
  bad_argument,       // a name, filter, DLC or option the caller got wrong
  io,                 // any other failing system call
  short_write,        // the socket took fewer bytes than one whole frame
  peer_closed,        // the other end of a socketpair / unix socket went away
  bus_off,            // an error frame reported bus-off: the controller left the bus
  error_passive,      // an error frame reported error-passive: the bus is degraded
  malformed_frame,    // wrong length / DLC / flags for what the frame claims to be
  unknown_cob_id,     // a CANopen COB-ID this master does not speak
  sdo_abort,          // a drive refused an SDO write (abort code in the message)
  timeout,            // an expected reply (boot-up, SDO, state change) did not come in time
  heartbeat_lost,     // a drive stopped sending heartbeats within its consumer timeout
  drive_fault,        // a drive is in fault and would not reset
  config,             // the bus configuration file is wrong
};

std::string_view to_string(CanErrorKind kind);

class CanError : public grconv::Error {
 public:
  CanError(CanErrorKind kind, const std::string& message)
      : grconv::Error(std::string(to_string(kind)) + ": " + message), kind_(kind) {}
  CanErrorKind kind() const { return kind_; }

 private:
  CanErrorKind kind_;
};

// Throws CanError(kind) with "what: strerror(errno)".
[[noreturn]] void throw_errno(CanErrorKind kind, const std::string& what, int err);

}  // namespace grconv::can
