#pragma once
// Waiting in tests for what another process or thread does: poll a condition until it holds or time runs out.
#include <chrono>
#include <thread>

namespace grconv::testing {

// Polls `done()` every 20 ms until it is true or `timeout` passes; true when done.
template <class F>
bool eventually(F done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

}  // namespace grconv::testing
