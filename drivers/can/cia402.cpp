#include "drivers/can/cia402.hpp"

namespace grconv::can::cia402 {

const char* to_string(State s) {
  switch (s) {
    case State::not_ready_to_switch_on: return "not ready to switch on";
    case State::switch_on_disabled: return "switch on disabled";
    case State::ready_to_switch_on: return "ready to switch on";
    case State::switched_on: return "switched on";
    case State::operation_enabled: return "operation enabled";
    case State::quick_stop_active: return "quick stop active";
    case State::fault_reaction_active: return "fault reaction active";
    case State::fault: return "fault";
    case State::unknown: return "unknown";
  }
  return "unknown";
}

State decode_statusword(std::uint16_t s) {
  switch (s & 0x4F) {
    case 0x00: return State::not_ready_to_switch_on;
    case 0x40: return State::switch_on_disabled;
    case 0x0F: return State::fault_reaction_active;
    case 0x08: return State::fault;
    default: break;
  }
  switch (s & 0x6F) {
    case 0x21: return State::ready_to_switch_on;
    case 0x23: return State::switched_on;
    case 0x27: return State::operation_enabled;
    case 0x07: return State::quick_stop_active;
    default: return State::unknown;
  }
}

std::uint16_t statusword_for(State state) {
  switch (state) {
    case State::not_ready_to_switch_on: return 0x0000;
    case State::switch_on_disabled: return 0x0040;
    case State::ready_to_switch_on: return 0x0021;
    case State::switched_on: return 0x0033;
    case State::operation_enabled: return 0x0037;
    case State::quick_stop_active: return 0x0017;
    case State::fault_reaction_active: return 0x001F;
    case State::fault: return 0x0008;
    case State::unknown: return 0x0000;
  }
  return 0x0000;
}

Command decode_controlword(std::uint16_t c, std::uint16_t previous) {
  if ((c & cw::fault_reset) && !(previous & cw::fault_reset)) return Command::fault_reset;
  if (!(c & 0x0002)) return Command::disable_voltage;            // xxxx xx0x
  if ((c & 0x0006) == 0x0002) return Command::quick_stop;        // xxxx x01x
  if ((c & 0x0007) == 0x0006) return Command::shutdown;          // xxxx x110
  if ((c & 0x000F) == 0x0007) return Command::switch_on;         // xxxx 0111
  if ((c & 0x000F) == 0x000F) return Command::enable_operation;  // xxxx 1111
  return Command::none;
}

State transition(State s, Command c) {
  if (c == Command::none) return s;
  switch (s) {
    case State::not_ready_to_switch_on:
    case State::fault_reaction_active:
    case State::unknown: return s;                                                        // automatic transitions only
    case State::fault: return c == Command::fault_reset ? State::switch_on_disabled : s;  // transition 15
    case State::switch_on_disabled: return c == Command::shutdown ? State::ready_to_switch_on : s;  // 2
    case State::ready_to_switch_on:
      if (c == Command::switch_on) return State::switched_on;                                           // 3
      if (c == Command::enable_operation) return State::operation_enabled;                              // 3 + 4
      if (c == Command::disable_voltage || c == Command::quick_stop) return State::switch_on_disabled;  // 7
      return s;
    case State::switched_on:
      if (c == Command::enable_operation) return State::operation_enabled;                              // 4
      if (c == Command::shutdown) return State::ready_to_switch_on;                                     // 6
      if (c == Command::disable_voltage || c == Command::quick_stop) return State::switch_on_disabled;  // 10
      return s;
    case State::operation_enabled:
      if (c == Command::switch_on) return State::switched_on;               // 5
      if (c == Command::shutdown) return State::ready_to_switch_on;         // 8
      if (c == Command::disable_voltage) return State::switch_on_disabled;  // 9
      if (c == Command::quick_stop) return State::quick_stop_active;        // 11
      return s;
    case State::quick_stop_active:
      if (c == Command::disable_voltage) return State::switch_on_disabled;  // 12
      if (c == Command::enable_operation) return State::operation_enabled;  // 16
      return s;
  }
  return s;
}

std::uint16_t controlword_toward_enabled(State state, std::uint16_t previous) {
  switch (state) {
    case State::switch_on_disabled: return cw::shutdown;
    case State::ready_to_switch_on: return cw::switch_on;
    case State::switched_on:
    case State::operation_enabled: return cw::enable_operation;
    case State::fault: return (previous & cw::fault_reset) ? cw::disable_voltage : cw::fault_reset;
    case State::quick_stop_active:
    case State::not_ready_to_switch_on:
    case State::fault_reaction_active:
    case State::unknown: return cw::disable_voltage;
  }
  return cw::disable_voltage;
}

std::uint16_t controlword_for_stop(State state) {
  return state == State::operation_enabled || state == State::quick_stop_active ? cw::quick_stop : cw::disable_voltage;
}

}  // namespace grconv::can::cia402
