#include "drivers/can/frame.hpp"

#include <cstdio>

#include "drivers/can/can_error.hpp"

namespace grconv::can {

::can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> data) {
  if (id > CAN_SFF_MASK)
    throw CanError(CanErrorKind::bad_argument, "standard CAN ID above 0x7FF: " + std::to_string(id));
  if (data.size() > CAN_MAX_DLEN)
    throw CanError(CanErrorKind::bad_argument,
                   "classic CAN payload of " + std::to_string(data.size()) + " bytes (max 8)");
  ::can_frame f{};
  f.can_id = id;
  f.len = static_cast<std::uint8_t>(data.size());
  std::size_t i = 0;
  for (std::uint8_t b : data) f.data[i++] = b;
  return f;
}

void validate_frame(const ::can_frame& f) {
  if (f.len > CAN_MAX_DLEN)
    throw CanError(CanErrorKind::malformed_frame, "payload length " + std::to_string(f.len) + " > 8 in " + describe(f));
  if (!is_extended(f) && !is_error_frame(f) && (f.can_id & CAN_EFF_MASK & ~CAN_SFF_MASK) != 0)
    throw CanError(CanErrorKind::malformed_frame, "11-bit frame with ID bits above 0x7FF: " + describe(f));
}

bool passes_filters(std::span<const ::can_filter> filters, const ::can_frame& f) {
  if (is_error_frame(f)) return false;
  for (const ::can_filter& flt : filters) {
    const bool inverted = (flt.can_id & CAN_INV_FILTER) != 0;
    const canid_t want = flt.can_id & ~CAN_INV_FILTER;
    const bool hit = (f.can_id & flt.can_mask) == (want & flt.can_mask);
    if (hit != inverted) return true;
  }
  return false;
}

::can_filter function_code_filter(canid_t function_code) {
  // Mask covers the function code bits and the EFF/RTR flags, so only standard data frames match.
  return ::can_filter{function_code & 0x780u, 0x780u | CAN_EFF_FLAG | CAN_RTR_FLAG};
}

std::string describe(const ::can_frame& f) {
  char buf[80];
  int n = 0;
  if (is_error_frame(f)) {
    n = std::snprintf(buf, sizeof buf, "ERR 0x%03X [%u]", f.can_id & CAN_ERR_MASK, f.len);
  } else if (is_extended(f)) {
    n = std::snprintf(buf, sizeof buf, "0x%08X%s [%u]", f.can_id & CAN_EFF_MASK, is_remote(f) ? " RTR" : "", f.len);
  } else {
    n = std::snprintf(buf, sizeof buf, "0x%03X%s [%u]", f.can_id & CAN_SFF_MASK, is_remote(f) ? " RTR" : "", f.len);
  }
  std::string s(buf, static_cast<std::size_t>(n));
  const unsigned shown = f.len <= CAN_MAX_DLEN ? f.len : CAN_MAX_DLEN;
  for (unsigned i = 0; i < shown; ++i) {
    std::snprintf(buf, sizeof buf, " %02X", f.data[i]);
    s += buf;
  }
  return s;
}

BusErrorReport decode_error_frame(const ::can_frame& f) {
  if (!is_error_frame(f)) throw CanError(CanErrorKind::malformed_frame, "not an error frame: " + describe(f));
  if (f.len != CAN_ERR_DLC)
    throw CanError(CanErrorKind::malformed_frame, "error frame with length " + std::to_string(f.len) + " (expected 8)");
  const canid_t cls = f.can_id & CAN_ERR_MASK;
  BusErrorReport r;
  r.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  r.restarted = (cls & CAN_ERR_RESTARTED) != 0;
  r.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  r.lost_arbitration = (cls & CAN_ERR_LOSTARB) != 0;
  r.no_ack = (cls & CAN_ERR_ACK) != 0;
  r.protocol_violation = (cls & CAN_ERR_PROT) != 0;
  r.transceiver_fault = (cls & CAN_ERR_TRX) != 0 && f.data[4] != CAN_ERR_TRX_UNSPEC;
  r.bus_error = (cls & CAN_ERR_BUSERROR) != 0;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t c = f.data[1];
    r.error_passive = (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    r.error_warning = (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0;
    r.back_to_active = (c & CAN_ERR_CRTL_ACTIVE) != 0;
    r.rx_overflow = (c & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
    r.tx_overflow = (c & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
  }
  r.tx_error_count = f.data[6];
  r.rx_error_count = f.data[7];
  return r;
}

std::string describe(const BusErrorReport& r) {
  std::string s;
  auto add = [&s](bool on, const char* what) {
    if (!on) return;
    if (!s.empty()) s += ", ";
    s += what;
  };
  add(r.bus_off, "bus-off");
  add(r.error_passive, "error-passive");
  add(r.error_warning, "error-warning");
  add(r.back_to_active, "back to error-active");
  add(r.restarted, "controller restarted");
  add(r.tx_timeout, "TX timeout");
  add(r.lost_arbitration, "lost arbitration");
  add(r.no_ack, "no ACK");
  add(r.protocol_violation, "protocol violation");
  add(r.transceiver_fault, "transceiver fault");
  add(r.bus_error, "bus error");
  add(r.rx_overflow, "RX overflow");
  add(r.tx_overflow, "TX overflow");
  if (s.empty()) s = "unspecified error";
  s += " (TEC " + std::to_string(r.tx_error_count) + ", REC " + std::to_string(r.rx_error_count) + ")";
  return s;
}

::can_frame make_bus_off_frame() {
  ::can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  f.len = CAN_ERR_DLC;
  return f;
}

::can_frame make_error_passive_frame(std::uint8_t tx_errors, std::uint8_t rx_errors) {
  ::can_frame f{};
  f.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;
  f.len = CAN_ERR_DLC;
  if (tx_errors >= CAN_ERROR_PASSIVE_THRESHOLD) f.data[1] |= CAN_ERR_CRTL_TX_PASSIVE;
  if (rx_errors >= CAN_ERROR_PASSIVE_THRESHOLD) f.data[1] |= CAN_ERR_CRTL_RX_PASSIVE;
  f.data[6] = tx_errors;
  f.data[7] = rx_errors;
  return f;
}

}  // namespace grconv::can
