#pragma once
// CiA 402 (IEC 61800-7-201) power drive state machine: status word → state, control word → command, the
// device-side transitions (used by the simulated drive) and the master's next control word toward a goal.
#include <cstdint>

namespace grconv::can::cia402 {

enum class State : std::uint8_t {
  not_ready_to_switch_on,
  switch_on_disabled,
  ready_to_switch_on,
  switched_on,
  operation_enabled,
  quick_stop_active,
  fault_reaction_active,
  fault,
  unknown,  // a status word that matches no state (a broken drive or a garbled frame)
};
const char* to_string(State s);

namespace sw {  // status word 0x6041 bits
inline constexpr std::uint16_t ready_to_switch_on = 1u << 0;
inline constexpr std::uint16_t switched_on = 1u << 1;
inline constexpr std::uint16_t operation_enabled = 1u << 2;
inline constexpr std::uint16_t fault = 1u << 3;
inline constexpr std::uint16_t voltage_enabled = 1u << 4;
inline constexpr std::uint16_t quick_stop = 1u << 5;  // 0 = quick stop active
inline constexpr std::uint16_t switch_on_disabled = 1u << 6;
inline constexpr std::uint16_t warning = 1u << 7;
inline constexpr std::uint16_t remote = 1u << 9;
inline constexpr std::uint16_t target_reached = 1u << 10;
inline constexpr std::uint16_t internal_limit_active = 1u << 11;
inline constexpr std::uint16_t following_error = 1u << 13;  // CSP: bit 13
}  // namespace sw

namespace cw {  // control word 0x6040 commands (bits 0 switch on, 1 enable voltage, 2 quick stop (low), 3 enable op, 7
                // fault reset)
inline constexpr std::uint16_t disable_voltage = 0x0000;
inline constexpr std::uint16_t quick_stop = 0x0002;
inline constexpr std::uint16_t shutdown = 0x0006;
inline constexpr std::uint16_t switch_on = 0x0007;  // also "disable operation"
inline constexpr std::uint16_t enable_operation = 0x000F;
inline constexpr std::uint16_t fault_reset = 0x0080;  // acts on the rising edge of bit 7
}  // namespace cw

enum class Command : std::uint8_t {
  none,
  disable_voltage,
  quick_stop,
  shutdown,
  switch_on,         // 0111: also "disable operation" from operation enabled
  enable_operation,  // 1111: also "switch on + enable operation" from ready to switch on
  fault_reset,       // rising edge of bit 7
};

// The state a status word reports (masks of CiA 402 table 30).
State decode_statusword(std::uint16_t statusword);
// The status word a drive in `state` reports (bits 0..6; voltage enabled from switched on up).
std::uint16_t statusword_for(State state);

// The command a control word carries, given the previous one (for the fault-reset edge).
Command decode_controlword(std::uint16_t controlword, std::uint16_t previous);

// Device side: the state after `command` in `state` (unchanged when the command does not apply there).
// Quick stop option code 6 is modelled: quick stop active stays there until disable voltage or enable operation.
State transition(State state, Command command);

// Master side: the control word that takes a drive in `state` one step toward operation enabled. In fault it
// alternates bit 7 (`previous` had it set → 0) so every reset attempt is a fresh rising edge.
std::uint16_t controlword_toward_enabled(State state, std::uint16_t previous);
// Master side: the control word that brings a drive to a standstill without power loss (quick stop from
// operation enabled; otherwise disable voltage, which is safe in every state).
std::uint16_t controlword_for_stop(State state);

}  // namespace grconv::can::cia402
