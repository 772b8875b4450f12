#include "drivers/can/can_error.hpp"

#include <cstring>

namespace grconv::can {

std::string_view to_string(CanErrorKind kind) {
  switch (kind) {
    case CanErrorKind::unsupported: return "CAN unsupported";
    case CanErrorKind::no_such_interface: return "no such CAN interface";
    case CanErrorKind::bad_argument: return "bad argument";
    case CanErrorKind::io: return "CAN I/O error";
    case CanErrorKind::short_write: return "short write";
    case CanErrorKind::peer_closed: return "peer closed";
    case CanErrorKind::bus_off: return "bus-off";
    case CanErrorKind::error_passive: return "error-passive";
    case CanErrorKind::malformed_frame: return "malformed frame";
    case CanErrorKind::unknown_cob_id: return "unknown COB-ID";
    case CanErrorKind::sdo_abort: return "SDO abort";
    case CanErrorKind::timeout: return "timeout";
    case CanErrorKind::heartbeat_lost: return "heartbeat lost";
    case CanErrorKind::drive_fault: return "drive fault";
    case CanErrorKind::config: return "CAN configuration";
  }
  return "CAN error";
}

void throw_errno(CanErrorKind kind, const std::string& what, int err) {
  throw CanError(kind, what + ": " + std::strerror(err));
}

}  // namespace grconv::can
