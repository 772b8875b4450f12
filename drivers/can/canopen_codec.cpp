#include <cstring>

#include "drivers/can/can_error.hpp"
#include "drivers/can/canopen.hpp"

namespace grconv::can::canopen {
namespace {

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

void check_node(std::uint8_t node, bool allow_broadcast) {
  if ((node == 0 && !allow_broadcast) || node > kMaxNodeId)
    throw CanError(CanErrorKind::bad_argument, "CANopen node id " + std::to_string(node) + " outside 1..127");
}

::can_frame frame(canid_t id, std::uint8_t len) {
  ::can_frame f{};
  f.can_id = id;
  f.len = len;
  return f;
}

bool known_nmt_command(std::uint8_t c) { return c == 0x01 || c == 0x02 || c == 0x80 || c == 0x81 || c == 0x82; }
bool known_nmt_state(std::uint8_t s) { return s == 0x00 || s == 0x04 || s == 0x05 || s == 0x7F; }

// Expedited transfer: command byte says how many of the 4 data bytes are unused (n) when the size bit is set.
std::uint8_t expedited_size(std::uint8_t command) {
  return (command & 0x01) ? static_cast<std::uint8_t>(4 - ((command >> 2) & 0x03)) : 4;
}

DecodeResult bad(const char* reason) { return {DecodeStatus::malformed, reason}; }
DecodeResult unknown(const char* reason) { return {DecodeStatus::unknown_cob_id, reason}; }

}  // namespace

const char* to_string(NmtCommand c) {
  switch (c) {
    case NmtCommand::start: return "start";
    case NmtCommand::stop: return "stop";
    case NmtCommand::enter_pre_operational: return "enter pre-operational";
    case NmtCommand::reset_node: return "reset node";
    case NmtCommand::reset_communication: return "reset communication";
  }
  return "unknown NMT command";
}

const char* to_string(NmtState s) {
  switch (s) {
    case NmtState::boot_up: return "boot-up";
    case NmtState::stopped: return "stopped";
    case NmtState::operational: return "operational";
    case NmtState::pre_operational: return "pre-operational";
  }
  return "unknown NMT state";
}

::can_frame encode(const NmtMessage& m) {
  check_node(m.node, true);
  if (!known_nmt_command(static_cast<std::uint8_t>(m.command)))
    throw CanError(CanErrorKind::bad_argument, "unknown NMT command " + std::to_string(static_cast<int>(m.command)));
  ::can_frame f = frame(cob::nmt, 2);
  f.data[0] = static_cast<std::uint8_t>(m.command);
  f.data[1] = m.node;
  return f;
}

::can_frame encode(const SyncMessage& m) {
  if (m.counter > 240)
    throw CanError(CanErrorKind::bad_argument, "SYNC counter " + std::to_string(m.counter) + " > 240");
  ::can_frame f = frame(cob::sync, m.counter ? 1 : 0);
  f.data[0] = m.counter;
  return f;
}

::can_frame encode(const EmcyMessage& m) {
  check_node(m.node, false);
  ::can_frame f = frame(cob::emcy + m.node, 8);
  put_u16(f.data, m.error_code);
  f.data[2] = m.error_register;
  std::memcpy(f.data + 3, m.manufacturer.data(), 5);
  return f;
}

::can_frame encode(const RpdoMessage& m) {
  check_node(m.node, false);
  ::can_frame f = frame(cob::rpdo1 + m.node, 6);
  put_u16(f.data, m.controlword);
  put_u32(f.data + 2, static_cast<std::uint32_t>(m.target_position));
  return f;
}

::can_frame encode(const TpdoMessage& m) {
  check_node(m.node, false);
  ::can_frame f = frame(cob::tpdo1 + m.node, 6);
  put_u16(f.data, m.statusword);
  put_u32(f.data + 2, static_cast<std::uint32_t>(m.actual_position));
  return f;
}

::can_frame encode(const HeartbeatMessage& m) {
  check_node(m.node, false);
  if (!known_nmt_state(static_cast<std::uint8_t>(m.state)))
    throw CanError(CanErrorKind::bad_argument, "unknown NMT state " + std::to_string(static_cast<int>(m.state)));
  ::can_frame f = frame(cob::heartbeat + m.node, 1);
  f.data[0] = static_cast<std::uint8_t>(m.state);
  return f;
}

::can_frame encode(const SdoRequest& m) {
  check_node(m.node, false);
  ::can_frame f = frame(cob::sdo_rx + m.node, 8);
  if (m.kind == SdoKind::download) {
    if (m.size < 1 || m.size > 4)
      throw CanError(CanErrorKind::bad_argument, "expedited SDO download of " + std::to_string(m.size) + " bytes");
    f.data[0] = static_cast<std::uint8_t>(0x23 | ((4 - m.size) << 2));  // ccs=1, expedited, size indicated
    put_u32(f.data + 4, m.value);
  } else {
    f.data[0] = 0x40;  // ccs=2: initiate upload
  }
  put_u16(f.data + 1, m.index);
  f.data[3] = m.subindex;
  return f;
}

::can_frame encode(const SdoResponse& m) {
  check_node(m.node, false);
  ::can_frame f = frame(cob::sdo_tx + m.node, 8);
  if (m.kind == SdoKind::download) {
    f.data[0] = 0x60;  // scs=3: download confirmed
  } else {
    if (m.size < 1 || m.size > 4)
      throw CanError(CanErrorKind::bad_argument, "expedited SDO upload of " + std::to_string(m.size) + " bytes");
    f.data[0] = static_cast<std::uint8_t>(0x43 | ((4 - m.size) << 2));  // scs=2, expedited, size indicated
    put_u32(f.data + 4, m.value);
  }
  put_u16(f.data + 1, m.index);
  f.data[3] = m.subindex;
  return f;
}

::can_frame encode(const SdoAbort& m) {
  check_node(m.node, false);
  ::can_frame f = frame((m.from_server ? cob::sdo_tx : cob::sdo_rx) + m.node, 8);
  f.data[0] = 0x80;
  put_u16(f.data + 1, m.index);
  f.data[3] = m.subindex;
  put_u32(f.data + 4, m.code);
  return f;
}

::can_frame encode(const Message& m) {
  return std::visit([](const auto& msg) { return encode(msg); }, m);
}

DecodeResult try_decode(const ::can_frame& f, Message& out) {
  if (is_error_frame(f)) return bad("error frame, not a CANopen message");
  if (is_extended(f)) return unknown("29-bit identifier: CANopen uses 11-bit COB-IDs");
  if (is_remote(f)) return bad("remote frame: not used by this CANopen subset");
  if (f.len > CAN_MAX_DLEN) return bad("payload length above 8");
  if (f.can_id > CAN_SFF_MASK) return bad("11-bit frame with bits above 0x7FF");
  const canid_t id = f.can_id & CAN_SFF_MASK;
  const canid_t function = id & 0x780;
  const std::uint8_t node = static_cast<std::uint8_t>(id & 0x7F);
  const std::uint8_t* d = f.data;

  if (id == cob::nmt) {
    if (f.len != 2) return bad("NMT with DLC other than 2");
    if (!known_nmt_command(d[0])) return bad("unknown NMT command specifier");
    if (d[1] > kMaxNodeId) return bad("NMT addressed to node id above 127");
    out = NmtMessage{static_cast<NmtCommand>(d[0]), d[1]};
    return {};
  }
  if (node == 0) {
    if (id == cob::sync) {
      if (f.len > 1) return bad("SYNC with DLC above 1");
      if (f.len == 1 && (d[0] == 0 || d[0] > 240)) return bad("SYNC counter outside 1..240");
      out = SyncMessage{f.len == 1 ? d[0] : std::uint8_t{0}};
      return {};
    }
    if (id == cob::time) return unknown("TIME is not used by this master");
    return unknown("node id 0 outside NMT and SYNC");
  }
  switch (function) {
    case cob::emcy:
      if (f.len != 8) return bad("EMCY with DLC other than 8");
      {
        EmcyMessage m{node, get_u16(d), d[2], {}};
        std::memcpy(m.manufacturer.data(), d + 3, 5);
        out = m;
      }
      return {};
    case cob::tpdo1:
      if (f.len != 6) return bad("TPDO1 with DLC other than 6 (status word + actual position)");
      out = TpdoMessage{node, get_u16(d), static_cast<std::int32_t>(get_u32(d + 2))};
      return {};
    case cob::rpdo1:
      if (f.len != 6) return bad("RPDO1 with DLC other than 6 (control word + target position)");
      out = RpdoMessage{node, get_u16(d), static_cast<std::int32_t>(get_u32(d + 2))};
      return {};
    case cob::heartbeat:
      if (f.len != 1) return bad("heartbeat with DLC other than 1");
      if (!known_nmt_state(d[0])) return bad("heartbeat with unknown NMT state");
      out = HeartbeatMessage{node, static_cast<NmtState>(d[0])};
      return {};
    case cob::sdo_rx:
    case cob::sdo_tx: {
      if (f.len != 8) return bad("SDO with DLC other than 8");
      const bool from_server = function == cob::sdo_tx;
      const std::uint8_t cmd = d[0];
      const std::uint16_t index = get_u16(d + 1);
      const std::uint8_t sub = d[3];
      const std::uint8_t cs = cmd >> 5;
      if (cs == 4) {
        out = SdoAbort{node, from_server, index, sub, get_u32(d + 4)};
        return {};
      }
      if (!from_server) {
        if (cs == 1) {
          if ((cmd & 0x02) == 0) return bad("segmented SDO download: only expedited transfers are supported");
          const std::uint8_t size = expedited_size(cmd);
          const std::uint32_t value = get_u32(d + 4) & (size == 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1));
          out = SdoRequest{node, SdoKind::download, index, sub, value, size};
          return {};
        }
        if (cs == 2) {
          out = SdoRequest{node, SdoKind::upload, index, sub, 0, 0};
          return {};
        }
        return bad("SDO client command specifier not supported (segment or block transfer)");
      }
      if (cs == 3) {
        out = SdoResponse{node, SdoKind::download, index, sub, 0, 0};
        return {};
      }
      if (cs == 2) {
        if ((cmd & 0x02) == 0) return bad("segmented SDO upload: only expedited transfers are supported");
        const std::uint8_t size = expedited_size(cmd);
        const std::uint32_t value = get_u32(d + 4) & (size == 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1));
        out = SdoResponse{node, SdoKind::upload, index, sub, value, size};
        return {};
      }
      return bad("SDO server command specifier not supported (segment or block transfer)");
    }
    default: break;
  }
  if (function >= 0x280 && function <= 0x500) return unknown("PDO2..PDO4 are not mapped by this master");
  return unknown("COB-ID outside the CiA 402 subset (NMT, SYNC, EMCY, PDO1, SDO, heartbeat)");
}

Message decode(const ::can_frame& frame_in) {
  Message m;
  const DecodeResult r = try_decode(frame_in, m);
  if (r.status == DecodeStatus::ok) return m;
  throw CanError(r.status == DecodeStatus::malformed ? CanErrorKind::malformed_frame : CanErrorKind::unknown_cob_id,
                 std::string(r.reason) + ": " + describe(frame_in));
}

const char* sdo_abort_text(std::uint32_t code) {
  switch (code) {
    case 0x05030000: return "toggle bit not alternated";
    case 0x05040000: return "SDO protocol timed out";
    case abort_code::command_specifier_invalid: return "command specifier not valid or unknown";
    case 0x05040005: return "out of memory";
    case abort_code::unsupported_access: return "unsupported access to an object";
    case 0x06010001: return "attempt to read a write-only object";
    case abort_code::read_only: return "attempt to write a read-only object";
    case abort_code::object_does_not_exist: return "object does not exist in the object dictionary";
    case 0x06040041: return "object cannot be mapped to the PDO";
    case 0x06060000: return "access failed due to a hardware error";
    case abort_code::length_mismatch: return "data type does not match, length of service parameter does not match";
    case 0x06090011: return "sub-index does not exist";
    case abort_code::value_range_exceeded: return "invalid value for parameter";
    case 0x06090031: return "value of parameter written too high";
    case 0x06090032: return "value of parameter written too low";
    case abort_code::general_error: return "general error";
    case 0x08000020: return "data cannot be transferred or stored to the application";
    case 0x08000021: return "data cannot be transferred because of local control";
    case abort_code::device_state: return "data cannot be transferred because of the present device state";
    default: return "unknown abort code";
  }
}

}  // namespace grconv::can::canopen
