#include "common/stop_signal.hpp"

#include <signal.h>

#include <atomic>

namespace grconv::program {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);  // what makes it safe to set in a signal handler
void (*g_also)() = nullptr;

void on_signal(int) {
  g_stop.store(true);
  if (g_also) g_also();
}

}  // namespace

void stop_on_signals(void (*also)()) {
  g_also = also;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop.load(); }

}  // namespace grconv::program
