#pragma once
// EMCY decoding (CiA 301 §7.2.7 error codes, CiA 402 drive-specific ones): code → text, error register bits.
#include <cstdint>
#include <string>

#include "drivers/can/canopen.hpp"

namespace grconv::can::canopen {

namespace emcy_code {
inline constexpr std::uint16_t no_error = 0x0000;  // "error reset": the drive cleared its errors
inline constexpr std::uint16_t generic = 0x1000;
inline constexpr std::uint16_t over_current = 0x2310;
inline constexpr std::uint16_t over_voltage = 0x3210;
inline constexpr std::uint16_t under_voltage = 0x3220;
inline constexpr std::uint16_t over_temperature = 0x4210;
inline constexpr std::uint16_t position_sensor = 0x7305;
inline constexpr std::uint16_t can_overrun = 0x8110;
inline constexpr std::uint16_t can_error_passive = 0x8120;
inline constexpr std::uint16_t heartbeat_error = 0x8130;
inline constexpr std::uint16_t recovered_from_bus_off = 0x8140;
inline constexpr std::uint16_t pdo_length_error = 0x8210;
inline constexpr std::uint16_t following_error = 0x8611;
inline constexpr std::uint16_t rpdo_timeout = 0x8250;  // the drive saw no SYNC/RPDO within its timeout
}  // namespace emcy_code

// Specific text where the code is a known one, else the text of its class ("voltage", "monitoring", …).
const char* emcy_code_text(std::uint16_t code);
// Bits of object 0x1001 as text: "generic, current, temperature"; "none" when 0.
std::string error_register_text(std::uint8_t reg);
// "node 3: 0x8611 following error (register: generic, manufacturer 00 00 00 00 00)".
std::string describe(const EmcyMessage& m);

}  // namespace grconv::can::canopen
