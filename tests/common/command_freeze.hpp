#pragma once
// What the controller commanded around the death of a peer it depends on (an edge node, a grasp publisher):
// the joint commands taken from 0.4 of the running motion until `watch_s` after the kill, with this host's
// steady clock. The tests assert that the arm was moving when the peer died and that the commands froze within
// the grasp watchdog, while the controller kept commanding the hold.
#include <chrono>
#include <thread>
#include <vector>

#include "drivers/dds/dds.hpp"
#include "drivers/dds/messages.hpp"

namespace grconv::testing {

struct CommandFreeze {
  bool moving_before_kill = false;  // a command changed in the 0.3 s before the kill
  double frozen_after_s = 0;        // from the kill to the last command that changed
  double last_command_after_s = 0;  // from the kill to the last command taken (the hold goes on)
};

// Takes commands for `before_s`, calls `kill()`, takes them for `watch_s` more.
template <class Kill>
CommandFreeze measure_command_freeze(dds::Reader<msg::JointCommand>& commands, double before_s, double watch_s,
                                     Kill kill) {
  struct Sample {
    double t;
    std::vector<double> q;
  };
  std::vector<Sample> log;
  const auto t0 = std::chrono::steady_clock::now();
  auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto take_until = [&](double end_s) {
    while (now_s() < end_s) {
      msg::JointCommand c;
      while (commands.try_take(c)) log.push_back({now_s(), c.command});
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  };
  take_until(before_s);
  const double t_kill = now_s();
  kill();
  take_until(t_kill + watch_s);
  CommandFreeze result;
  double last_change = -1;
  for (size_t k = 1; k < log.size(); ++k) {
    if (log[k].q == log[k - 1].q) continue;
    last_change = log[k].t;
    result.moving_before_kill = result.moving_before_kill || (log[k].t > t_kill - 0.3 && log[k].t <= t_kill);
  }
  result.frozen_after_s = last_change - t_kill;
  result.last_command_after_s = log.empty() ? -t_kill : log.back().t - t_kill;
  return result;
}

}  // namespace grconv::testing
