#include <gtest/gtest.h>

#include "drivers/can/cia402.hpp"

namespace grconv::can::cia402 {
namespace {

constexpr State kAll[] = {State::not_ready_to_switch_on, State::switch_on_disabled,
                          State::ready_to_switch_on,     State::switched_on,
                          State::operation_enabled,      State::quick_stop_active,
                          State::fault_reaction_active,  State::fault};

TEST(Cia402, StatuswordDecodesEveryState) {
  // Status words as drives report them (CiA 402 table 30), with unrelated high bits set to show they are masked.
  EXPECT_EQ(decode_statusword(0x0000), State::not_ready_to_switch_on);
  EXPECT_EQ(decode_statusword(0x0250), State::switch_on_disabled);
  EXPECT_EQ(decode_statusword(0x0231), State::ready_to_switch_on);
  EXPECT_EQ(decode_statusword(0x0233), State::switched_on);
  EXPECT_EQ(decode_statusword(0x1637), State::operation_enabled);
  EXPECT_EQ(decode_statusword(0x0217), State::quick_stop_active);
  EXPECT_EQ(decode_statusword(0x021F), State::fault_reaction_active);
  EXPECT_EQ(decode_statusword(0x0218), State::fault);
  EXPECT_EQ(decode_statusword(0x0003), State::unknown);
  for (State s : kAll) EXPECT_EQ(decode_statusword(statusword_for(s)), s) << to_string(s);
}

TEST(Cia402, ControlwordCommands) {
  EXPECT_EQ(decode_controlword(cw::shutdown, 0), Command::shutdown);
  EXPECT_EQ(decode_controlword(cw::switch_on, 0), Command::switch_on);
  EXPECT_EQ(decode_controlword(cw::enable_operation, 0), Command::enable_operation);
  EXPECT_EQ(decode_controlword(cw::disable_voltage, 0), Command::disable_voltage);
  EXPECT_EQ(decode_controlword(cw::quick_stop, 0), Command::quick_stop);
  EXPECT_EQ(decode_controlword(cw::fault_reset, 0), Command::fault_reset);
  EXPECT_NE(decode_controlword(cw::fault_reset, cw::fault_reset), Command::fault_reset) << "only a rising edge resets";
}

TEST(Cia402, DeviceTransitionsFollowTheStandard) {
  EXPECT_EQ(transition(State::switch_on_disabled, Command::shutdown), State::ready_to_switch_on);        // 2
  EXPECT_EQ(transition(State::ready_to_switch_on, Command::switch_on), State::switched_on);              // 3
  EXPECT_EQ(transition(State::switched_on, Command::enable_operation), State::operation_enabled);        // 4
  EXPECT_EQ(transition(State::operation_enabled, Command::switch_on), State::switched_on);               // 5
  EXPECT_EQ(transition(State::switched_on, Command::shutdown), State::ready_to_switch_on);               // 6
  EXPECT_EQ(transition(State::ready_to_switch_on, Command::quick_stop), State::switch_on_disabled);      // 7
  EXPECT_EQ(transition(State::operation_enabled, Command::shutdown), State::ready_to_switch_on);         // 8
  EXPECT_EQ(transition(State::operation_enabled, Command::disable_voltage), State::switch_on_disabled);  // 9
  EXPECT_EQ(transition(State::switched_on, Command::disable_voltage), State::switch_on_disabled);        // 10
  EXPECT_EQ(transition(State::operation_enabled, Command::quick_stop), State::quick_stop_active);        // 11
  EXPECT_EQ(transition(State::quick_stop_active, Command::disable_voltage), State::switch_on_disabled);  // 12
  EXPECT_EQ(transition(State::fault, Command::fault_reset), State::switch_on_disabled);                  // 15
  EXPECT_EQ(transition(State::quick_stop_active, Command::enable_operation), State::operation_enabled);  // 16
  // Commands that do not apply leave the state alone.
  EXPECT_EQ(transition(State::fault, Command::enable_operation), State::fault);
  EXPECT_EQ(transition(State::switch_on_disabled, Command::enable_operation), State::switch_on_disabled);
  EXPECT_EQ(transition(State::quick_stop_active, Command::quick_stop), State::quick_stop_active);
}

// The master's control words drive the device model from any state to operation enabled, fault included.
TEST(Cia402, MasterReachesOperationEnabledFromEveryState) {
  for (State start : kAll) {
    if (start == State::not_ready_to_switch_on || start == State::fault_reaction_active) continue;  // automatic
    State s = start;
    std::uint16_t previous = 0;
    int steps = 0;
    while (s != State::operation_enabled && steps < 10) {
      const std::uint16_t c = controlword_toward_enabled(s, previous);
      s = transition(s, decode_controlword(c, previous));
      previous = c;
      ++steps;
    }
    EXPECT_EQ(s, State::operation_enabled) << "from " << to_string(start);
    EXPECT_LE(steps, 5) << "from " << to_string(start);
  }
}

TEST(Cia402, FaultResetRetriesWithFreshEdges) {
  // A fault that does not clear: the master alternates bit 7 so each retry is a rising edge.
  std::uint16_t previous = 0;
  int edges = 0;
  for (int i = 0; i < 6; ++i) {
    const std::uint16_t c = controlword_toward_enabled(State::fault, previous);
    if (decode_controlword(c, previous) == Command::fault_reset) ++edges;
    previous = c;
  }
  EXPECT_EQ(edges, 3);
}

TEST(Cia402, StopControlword) {
  EXPECT_EQ(controlword_for_stop(State::operation_enabled), cw::quick_stop);
  EXPECT_EQ(transition(State::operation_enabled, decode_controlword(cw::quick_stop, cw::enable_operation)),
            State::quick_stop_active);
  EXPECT_EQ(controlword_for_stop(State::switched_on), cw::disable_voltage);
}

}  // namespace
}  // namespace grconv::can::cia402
