#include "drivers/can/emcy.hpp"

#include <cstdio>

namespace grconv::can::canopen {

const char* emcy_code_text(std::uint16_t code) {
  switch (code) {
    case emcy_code::no_error: return "error reset or no error";
    case emcy_code::generic: return "generic error";
    case 0x2110: return "short circuit / earth leakage (input)";
    case 0x2220: return "continuous over-current (inside the device)";
    case emcy_code::over_current: return "continuous over-current (output)";
    case 0x2320: return "short circuit (output)";
    case emcy_code::over_voltage: return "DC link over-voltage";
    case emcy_code::under_voltage: return "DC link under-voltage";
    case emcy_code::over_temperature: return "excess temperature (device)";
    case 0x4310: return "excess temperature (drive)";
    case 0x5530: return "EEPROM / data storage error";
    case 0x6100: return "internal software error";
    case emcy_code::position_sensor: return "incremental sensor 1 fault";
    case emcy_code::can_overrun: return "CAN overrun (objects lost)";
    case emcy_code::can_error_passive: return "CAN in error-passive mode";
    case emcy_code::heartbeat_error: return "life guard or heartbeat error";
    case emcy_code::recovered_from_bus_off: return "recovered from bus-off";
    case 0x8150: return "CAN-ID collision";
    case emcy_code::pdo_length_error: return "PDO not processed due to length error";
    case 0x8220: return "PDO length exceeded";
    case 0x8240: return "unexpected SYNC data length";
    case emcy_code::rpdo_timeout: return "RPDO timeout";
    case emcy_code::following_error: return "following error";
    case 0x8612: return "reference limit";
    default: break;
  }
  switch (code >> 12) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return (code >> 8) == 0x81 ? "communication" : (code >> 8) == 0x82 ? "protocol error" : "monitoring";
    case 0x9: return "external error";
    case 0xF: return (code >> 8) == 0xFF ? "device specific" : "additional functions";
    default: return "unknown error code";
  }
}

std::string error_register_text(std::uint8_t reg) {
  static const char* const names[8] = {"generic",       "current",        "voltage",  "temperature",
                                       "communication", "device profile", "reserved", "manufacturer"};
  std::string s;
  for (int bit = 0; bit < 8; ++bit) {
    if (!(reg & (1u << bit))) continue;
    if (!s.empty()) s += ", ";
    s += names[bit];
  }
  return s.empty() ? "none" : s;
}

std::string describe(const EmcyMessage& m) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "node %u: 0x%04X ", m.node, m.error_code);
  std::string s = buf;
  s += emcy_code_text(m.error_code);
  s += " (register: " + error_register_text(m.error_register) + ", manufacturer";
  for (std::uint8_t b : m.manufacturer) {
    std::snprintf(buf, sizeof buf, " %02X", b);
    s += buf;
  }
  return s + ")";
}

}  // namespace grconv::can::canopen
